"""Collect zoo runs of the HRL2E paper's experiment into ``docs/results/fig3/``: per run a CSV
``step,success_rate,mean_return`` (step = environment steps since the start, random phase
included; one row per evaluation) and the zoo's ``evaluations.npz`` (joined across ``-i``
continuations), the ``sb3-hrl2e plot --after-warmup`` figure, the mean evaluation return on the
same axis, and a table against the paper's Fig. 3(a).

    python scripts/fig3_results.py -f ~/sb3-hrl2e-runs/logs --env AntMazeHRL2E --algos hrl2e hiro \\
        --out docs/results/fig3
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

import envs
from sb3_hrl2e.plots import continued_from, evaluation_history, final_runs, learning_starts_of, plot_success

# The HRL2E paper's Fig. 3(a) (AntMaze success rate, mean of 5 seeds), read off by eye from the
# authors' published figure (github qin-you/HRL2E, readme_data/results.png); x = steps after the
# 1e5 random steps. Approximate to about +-0.03.
PAPER_FIG3A = {
    "hrl2e": {70_000: 0.0, 140_000: 0.15, 210_000: 0.51, 280_000: 0.81, 350_000: 0.79, 420_000: 0.84, 490_000: 0.90},
    "hiro": {140_000: 0.0, 210_000: 0.02, 280_000: 0.15, 350_000: 0.26, 420_000: 0.30, 490_000: 0.32, 630_000: 0.47},
    "hac": {210_000: 0.0, 280_000: 0.08, 350_000: 0.31, 420_000: 0.72, 490_000: 0.89},
}


def chain_of(run: Path) -> list[str]:
    """The folder names of ``run`` and of the runs it continues, oldest first."""
    names = [run.name]
    while (run := continued_from(run)) is not None:
        names.insert(0, run.name)
    return names


def plot_returns(folder: Path, env_id: str, algos: list[str], out: Path) -> None:
    """Mean evaluation return (1500-step episodes; the paper's Fig. 3(c) shows the training
    episodes' return) against steps after the warm-up, one line per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    for algo in algos:
        for run in final_runs(folder, algo, env_id):
            history, start = evaluation_history(run), learning_starts_of(run)
            keep = history["timesteps"] >= start
            ax.plot(history["timesteps"][keep] - start, history["results"][keep].mean(axis=1), label=f"{algo.upper()} ({run.name})")
    ax.set_xlabel("steps after the random warm-up (learning_starts)")
    ax.set_ylabel("mean evaluation return")
    ax.set_title(env_id)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    print(f"wrote {out}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("-f", "--folder", type=Path, required=True, help="the zoo's log folder")
    parser.add_argument("--env", default="AntMazeHRL2E")
    parser.add_argument("--algos", nargs="+", default=["hrl2e", "hiro"])
    parser.add_argument("--out", type=Path, default=Path("docs/results/fig3"))
    args = parser.parse_args()
    env_id = envs.resolve_env_id(args.env)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for algo in args.algos:
        for run in final_runs(args.folder, algo, env_id):
            history = evaluation_history(run)
            start = learning_starts_of(run)
            name = f"{algo}_{run.name}"
            with open(args.out / f"{name}.csv", "w", newline="") as f:
                writer = csv.writer(f)
                writer.writerow(["step", "success_rate", "mean_return"])
                for step, successes, results in zip(history["timesteps"], history["successes"], history["results"]):
                    writer.writerow([int(step), float(np.mean(successes)), round(float(np.mean(results)), 1)])
            np.savez(args.out / f"{name}_evaluations.npz", **history)
            rates = dict(zip(history["timesteps"] - start, history["successes"].mean(axis=1)))
            for x, paper in PAPER_FIG3A.get(algo, {}).items():
                rows.append((algo, run.name, x, x + start, paper, rates.get(x)))
            print(f"{name}: {len(history['timesteps'])} evaluations up to step {int(history['timesteps'][-1])} "
                  f"(runs {' -> '.join(chain_of(run))})")
    plot_success(args.folder, env_id, args.algos, args.out / "fig3a_success", title=env_id, after_warmup=True)
    plot_returns(args.folder, env_id, args.algos, args.out / "evaluation_return.png")
    with open(args.out / "comparison.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["algo", "run", "steps_after_warmup", "env_steps", "paper_fig3a", "ours"])
        for algo, run, x, step, paper, ours in rows:
            writer.writerow([algo, run, x, step, paper, "" if ours is None else float(ours)])
    print(f"wrote {args.out}/comparison.csv")


if __name__ == "__main__":
    main()
