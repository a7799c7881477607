"""A sweep's summary table from the evaluations of each run: for each algorithm, env and evaluation
protocol (the zoo's ``evaluations.npz`` and each ``evaluations_<protocol>.npz``, e.g. the HRL2E
authors' ``authors-replan`` on the paper's tasks), over seeds: the final and the best success rate,
each as its mean +- std and, as Agarwal et al. (NeurIPS 2021) recommend, its mean and IQM with 95 %
bootstrap confidence intervals (:mod:`sb3_hrl2e.zoo.metrics`); and the first evaluation step with a
positive success rate, mean +- std over the seeds that reached one (how many did is its own column).
"""

from __future__ import annotations

import csv
import glob
import math
import os
from typing import Sequence

import numpy as np

from sb3_hrl2e.zoo.metrics import first_success, iqm_estimate, mean_estimate

#: the columns of each success rate (``final_success``, ``best_success``) after its name
RATE_COLUMNS = ("mean", "std", "mean_ci_low", "mean_ci_high", "iqm", "iqm_ci_low", "iqm_ci_high")
COLUMNS = (
    "algo", "env", "protocol", "seeds", *[f"{rate}_{column}" for rate in ("final_success", "best_success") for column in RATE_COLUMNS],
    "first_success_step_mean", "first_success_step_std", "seeds_with_success",
)


def run_scores(path: str | os.PathLike) -> tuple[float, float, float]:
    """``(final, best success rate, first step with a positive one or NaN)`` of one run's
    ``evaluations.npz``; all NaN when it has no evaluation with ``successes``."""
    with np.load(path) as data:
        if "successes" not in data or data["successes"].size == 0:
            return math.nan, math.nan, math.nan
        steps, rates = data["timesteps"], data["successes"].astype(float).mean(axis=1)
    first = first_success(steps, rates)
    return float(rates[-1]), float(rates.max()), math.nan if first is None else float(first)


def _mean_std(values: Sequence[float]) -> tuple[float, float]:
    values = [v for v in values if not math.isnan(v)]
    return (float(np.mean(values)), float(np.std(values))) if values else (math.nan, math.nan)


def _rate_columns(rates: Sequence[float]) -> tuple[float, ...]:
    """:data:`RATE_COLUMNS` of a success rate over seeds (the seeds with evaluations); all NaN for none."""
    rates = [r for r in rates if not math.isnan(r)]
    if not rates:
        return (math.nan,) * len(RATE_COLUMNS)
    mean, iqm = mean_estimate(rates), iqm_estimate(rates)
    return (mean.point, float(np.std(rates)), mean.low, mean.high, *iqm)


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
            algo, env, protocol, len(cell), *_rate_columns(final), *_rate_columns(best), *_mean_std(first),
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
    """The rows as an aligned text table: success rates as ``estimate [95% CI]``, the first step
    as ``mean +- std``; ``-`` where no seed has a value."""

    def pm(row: dict, name: str) -> str:
        mean, std = row[f"{name}_mean"], row[f"{name}_std"]
        return "-" if math.isnan(mean) else f"{mean:.0f} +- {std:.0f}"

    def ci(row: dict, name: str) -> str:
        point, low, high = row[name], row[f"{name}_ci_low"], row[f"{name}_ci_high"]
        return "-" if math.isnan(point) else f"{point:.2f} [{low:.2f}, {high:.2f}]"

    header = ("algo", "env", "protocol", "seeds", "final success: mean [95% CI]", "IQM [95% CI]", "best success: mean [95% CI]",
              "first step with success")
    lines = [header] + [
        (row["algo"], row["env"], row["protocol"], str(row["seeds"]), ci(row, "final_success_mean"), ci(row, "final_success_iqm"),
         ci(row, "best_success_mean"), f"{pm(row, 'first_success_step')} ({row['seeds_with_success']}/{row['seeds']} seeds)")
        for row in rows
    ]
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join("  ".join(cell.ljust(width) for cell, width in zip(line, widths)).rstrip() for line in lines)
