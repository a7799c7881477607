"""Plot learning curves written by ``scripts/learning_curve.py``: success rate and the mean
low-level intrinsic return against environment steps, one line per CSV.

    python scripts/plot_learning_curves.py docs/results/hrl2e_antmaze_seed0.csv \
        docs/results/hiro_antmaze_seed0.csv -o docs/results/antmaze_learning_curves.png
"""

from __future__ import annotations

import argparse
import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("csv", nargs="+", type=pathlib.Path)
    parser.add_argument("-o", "--out", type=pathlib.Path, required=True)
    args = parser.parse_args()
    fig, (ax_success, ax_intrinsic) = plt.subplots(1, 2, figsize=(10, 3.8))
    for path in args.csv:
        rows = list(csv.DictReader(path.open()))
        steps = [int(r["step"]) for r in rows]
        label = path.stem.replace("_", " ")
        ax_success.plot(steps, [float(r["success_rate"]) for r in rows], marker="o", label=label)
        ax_intrinsic.plot(steps, [float(r["low_level_intrinsic_return"]) for r in rows], marker="o", label=label)
    ax_success.set(xlabel="environment steps", ylabel="success rate (20 episodes)", ylim=(-0.05, 1.05))
    ax_intrinsic.set(xlabel="environment steps", ylabel="low-level intrinsic return per segment")
    for ax in (ax_success, ax_intrinsic):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
