"""A sweep's summary table from the zoo's ``evaluations.npz`` of each run: for each algorithm and env,
the mean +- std over seeds of the final and of the best success rate, and of the first evaluation
step with a positive success rate (over the seeds that reached one; how many did is its own column).
"""

from __future__ import annotations

import csv
import math
import os
from typing import Sequence

import numpy as np

COLUMNS = (
    "algo", "env", "seeds", "final_success_mean", "final_success_std", "best_success_mean", "best_success_std",
    "first_success_step_mean", "first_success_step_std", "seeds_with_success",
)


def run_scores(path: str | os.PathLike) -> tuple[float, float, float]:
    """``(final, best success rate, first step with a positive one or NaN)`` of one run's
    ``evaluations.npz``; all NaN when it has no evaluation with ``successes``."""
    with np.load(path) as data:
        if "successes" not in data or data["successes"].size == 0:
            return math.nan, math.nan, math.nan
        steps, rates = data["timesteps"], data["successes"].astype(float).mean(axis=1)
    positive = steps[rates > 0]
    return float(rates[-1]), float(rates.max()), float(positive[0]) if positive.size else math.nan


def _mean_std(values: Sequence[float]) -> tuple[float, float]:
    values = [v for v in values if not math.isnan(v)]
    return (float(np.mean(values)), float(np.std(values))) if values else (math.nan, math.nan)


def summarize(runs: Sequence[tuple[str, str, str | os.PathLike]]) -> list[dict]:
    """One row (:data:`COLUMNS`) per (algo, env) of ``runs``, in their order; ``runs`` are
    ``(algo, env_id, run folder)``, one per seed. A run without ``evaluations.npz`` counts no seed."""
    scores: dict[tuple[str, str], list[tuple[float, float, float]]] = {}
    for algo, env, folder in runs:
        path = os.path.join(folder, "evaluations.npz")
        cell = scores.setdefault((algo, env), [])
        if os.path.isfile(path):
            cell.append(run_scores(path))
    rows = []
    for (algo, env), cell in scores.items():
        final, best, first = (list(column) for column in zip(*cell)) if cell else ([], [], [])
        rows.append(dict(zip(COLUMNS, (
            algo, env, len(cell), *_mean_std(final), *_mean_std(best), *_mean_std(first),
            sum(not math.isnan(step) for step in first),
        ))))
    return rows


def write_csv(rows: Sequence[dict], path: str | os.PathLike) -> None:
    """The rows as CSV with a header of :data:`COLUMNS`."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def format_table(rows: Sequence[dict]) -> str:
    """The rows as an aligned text table: ``mean +- std`` cells, ``-`` where no seed has a value."""

    def pm(row: dict, name: str, fmt: str) -> str:
        mean, std = row[f"{name}_mean"], row[f"{name}_std"]
        return "-" if math.isnan(mean) else f"{mean:{fmt}} +- {std:{fmt}}"

    header = ("algo", "env", "seeds", "final success", "best success", "first step with success")
    lines = [header] + [
        (row["algo"], row["env"], str(row["seeds"]), pm(row, "final_success", ".2f"), pm(row, "best_success", ".2f"),
         f"{pm(row, 'first_success_step', '.0f')} ({row['seeds_with_success']}/{row['seeds']} seeds)")
        for row in rows
    ]
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join("  ".join(cell.ljust(width) for cell, width in zip(line, widths)).rstrip() for line in lines)
