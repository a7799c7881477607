"""A sweep's summary table from the evaluations of each run: for each algorithm, env and evaluation
protocol (the zoo's ``evaluations.npz`` and each ``evaluations_<protocol>.npz``, e.g. the HRL2E
authors' ``authors-replan`` on the paper's tasks), the mean +- std over seeds of the final and of the
best success rate, and of the first evaluation step with a positive success rate (over the seeds
that reached one; how many did is its own column).
"""

from __future__ import annotations

import csv
import glob
import math
import os
from typing import Sequence

import numpy as np

COLUMNS = (
    "algo", "env", "protocol", "seeds", "final_success_mean", "final_success_std", "best_success_mean", "best_success_std",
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


def run_protocols(folder: str | os.PathLike) -> dict[str, str]:
    """Protocol name -> evaluations file of a run folder: ``evaluations.npz`` under the name it
    records (``"primary"`` for a file without one), then each ``evaluations_<protocol>.npz``."""
    found = {}
    primary = os.path.join(folder, "evaluations.npz")
    if os.path.isfile(primary):
        with np.load(primary) as data:
            found[str(data["protocol"]) if "protocol" in data else "primary"] = primary
    for path in sorted(glob.glob(os.path.join(glob.escape(os.fspath(folder)), "evaluations_*.npz"))):
        found[os.path.basename(path)[len("evaluations_"):-len(".npz")]] = path
    return found


def summarize(runs: Sequence[tuple[str, str, str | os.PathLike]]) -> list[dict]:
    """One row (:data:`COLUMNS`) per (algo, env, protocol) of ``runs``, in their order; ``runs`` are
    ``(algo, env_id, run folder)``, one per seed. A run without evaluations counts no seed."""
    scores: dict[tuple[str, str, str], list[tuple[float, float, float]]] = {}
    for algo, env, folder in runs:
        for protocol, path in run_protocols(folder).items():
            scores.setdefault((algo, env, protocol), []).append(run_scores(path))
    for algo, env, _ in runs:  # a pair no run of which was evaluated: one row of no seeds
        if not any(key[:2] == (algo, env) for key in scores):
            scores[(algo, env, "-")] = []
    rows = []
    for (algo, env, protocol), cell in scores.items():
        final, best, first = (list(column) for column in zip(*cell)) if cell else ([], [], [])
        rows.append(dict(zip(COLUMNS, (
            algo, env, protocol, len(cell), *_mean_std(final), *_mean_std(best), *_mean_std(first),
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

    header = ("algo", "env", "protocol", "seeds", "final success", "best success", "first step with success")
    lines = [header] + [
        (row["algo"], row["env"], row["protocol"], str(row["seeds"]), pm(row, "final_success", ".2f"), pm(row, "best_success", ".2f"),
         f"{pm(row, 'first_success_step', '.0f')} ({row['seeds_with_success']}/{row['seeds']} seeds)")
        for row in rows
    ]
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join("  ".join(cell.ljust(width) for cell, width in zip(line, widths)).rstrip() for line in lines)
