"""Collect the learning check on ``hrl2e/AntCorridor-v0`` into ``docs/results/corridor/``: per run a CSV
``step,learning_step,success_rate,mean_return,closest_distance`` (one row per evaluation; step =
environment steps since the start, learning_step = steps after the random warm-up), its
``evaluations.npz``, and one figure with the success rate and the mean closest distance to the
target against learning steps, one line per run.

    python scripts/corridor_results.py --out docs/results/corridor \\
        hiro_env_s0=/tmp/runs/corridor/hiro_env_s0/logs/hiro/hrl2e-AntCorridor-v0_1 ...
"""

from __future__ import annotations

import argparse
import csv
import shutil
from pathlib import Path

import numpy as np

from sb3_hrl2e.zoo.runs import learning_starts_of


def collect(label: str, run: Path, out: Path) -> dict[str, np.ndarray]:
    """Write ``<label>.csv`` and ``<label>_evaluations.npz``; return the run's curves."""
    with np.load(run / "evaluations.npz") as data:
        steps, successes, returns, closest = (data[k] for k in ("timesteps", "successes", "results", "closest_distances"))
    start = learning_starts_of(run)
    curves = {
        "step": steps, "learning_step": steps - start, "success_rate": successes.mean(axis=1),
        "mean_return": returns.mean(axis=1), "closest_distance": closest.mean(axis=1),
    }
    with open(out / f"{label}.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(list(curves))
        for row in zip(*curves.values()):
            writer.writerow([int(row[0]), int(row[1]), float(row[2]), round(float(row[3]), 1), round(float(row[4]), 2)])
    shutil.copyfile(run / "evaluations.npz", out / f"{label}_evaluations.npz")
    return curves


def plot(curves: dict[str, dict[str, np.ndarray]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    for label, curve in curves.items():
        style = "-" if "_env_" in label else "--"
        top.plot(curve["learning_step"], curve["success_rate"], style, label=label)
        bottom.plot(curve["learning_step"], curve["closest_distance"], style, label=label)
    top.set_ylabel("success rate")
    top.set_ylim(-0.02, 1.02)
    bottom.set_ylabel("mean closest distance to the target")
    bottom.axhline(5.0, color="0.5", linewidth=0.8)
    bottom.set_xlabel("steps after the 1e5 random steps")
    top.set_title("hrl2e/AntCorridor-v0: 10 episodes of 500 steps every 1e4 steps")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    top.legend(fontsize=8)
    fig.tight_layout()
    for suffix in (".png", ".svg"):
        fig.savefig(out / f"corridor_learning{suffix}", dpi=130)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="label=run folder")
    parser.add_argument("--out", type=Path, default=Path("docs/results/corridor"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    curves = {}
    for item in args.runs:
        label, folder = item.split("=", 1)
        curves[label] = collect(label, Path(folder), args.out)
        c = curves[label]
        first = c["learning_step"][c["success_rate"] > 0]
        print(f"{label}: {len(c['step'])} evaluations to step {int(c['step'][-1])}; first success at "
              f"{int(first[0]) if first.size else 'none'} learning steps; final success {c['success_rate'][-1]:.1f}, "
              f"closest distance {c['closest_distance'][-1]:.1f}")
    plot(curves, args.out)
    print(f"wrote {args.out}/corridor_learning.png and .svg")


if __name__ == "__main__":
    main()
