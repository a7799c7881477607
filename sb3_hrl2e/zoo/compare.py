"""``sb3-hrl2e compare``: algorithms compared over seeds at given steps, with the metrics of Agarwal
et al. (NeurIPS 2021; :mod:`sb3_hrl2e.zoo.metrics`), from the runs ``sb3-hrl2e plot`` draws.

    sb3-hrl2e compare -f logs --env AntMazeHRL2E --algos hrl2e hiro hac --at 280000 350000 --after-warmup \\
        --protocol hrl2e authors-replan --out docs/results/fig3/five_seeds

The runs are read as ``plot`` reads them (:func:`sb3_hrl2e.zoo.runs.success_curves`: one run per seed,
``-i`` continuations joined, ``--protocol``'s evaluation files, ``--after-warmup``'s x-axis), and a
step is in the units of ``plot``'s x-axis. Each run's score at a step is its success rate at its
evaluation at exactly that step: a run without one (stopped earlier, or evaluated on another grid)
is an error that lists the steps it has, never a neighbour's value.

Three tables, printed and written as CSV:

- ``<out>.csv``, per algorithm, protocol and step: ``algo,protocol,step,n_seeds,mean,mean_ci_low,
  mean_ci_high,iqm,iqm_ci_low,iqm_ci_high`` (95 % percentile bootstrap intervals over seeds);
- ``<out>_improvement.csv``, per ordered pair of algorithms, protocol and step:
  ``algo_x,algo_y,protocol,step,probability,ci_low,ci_high``, P(X > Y) and its interval;
- ``<out>_first_success.csv``, per algorithm, protocol and run: ``algo,protocol,seed,run,
  first_success_step,last_step``, the step of its first evaluation with a positive success rate
  (empty: none up to its last evaluation, ``last_step``).

The protocol column is the ``--protocol`` name, or ``primary`` for each run's ``evaluations.npz``
(its primary protocol) when none is given.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Optional, Sequence

from sb3_hrl2e.zoo.runs import X_AXIS, SuccessCurve, rates_at, success_curves
from sb3_hrl2e.zoo.metrics import first_success, improvement_estimate, iqm_estimate, mean_estimate

PRIMARY = "primary"
SCORE_COLUMNS = ("algo", "protocol", "step", "n_seeds", "mean", "mean_ci_low", "mean_ci_high", "iqm", "iqm_ci_low", "iqm_ci_high")
IMPROVEMENT_COLUMNS = ("algo_x", "algo_y", "protocol", "step", "probability", "ci_low", "ci_high")
FIRST_SUCCESS_COLUMNS = ("algo", "protocol", "seed", "run", "first_success_step", "last_step")


def compare(folder: str | os.PathLike, env_id: str, algos: Sequence[str], steps: Sequence[int],
            protocols: Sequence[Optional[str]] = (None,), after_warmup: bool = False) -> dict[str, list[dict]]:
    """The three tables of the module's docstring as lists of rows (dicts keyed by their columns):
    ``"scores"``, ``"improvement"`` and ``"first_success"``.

    :param protocols: evaluation protocols (None: each run's ``evaluations.npz``)
    :raises FileNotFoundError: an algorithm without runs, or a run without that protocol's evaluations
    :raises ValueError: a run without an evaluation at one of ``steps`` (the message lists its steps),
        fewer than two algorithms, or a repeated one
    """
    if len(algos) < 2 or len(set(algos)) != len(algos):
        raise ValueError(f"--algos needs two or more different algorithms to compare, got {list(algos)}")
    tables: dict[str, list[dict]] = {"scores": [], "improvement": [], "first_success": []}
    for protocol in protocols:
        name = protocol or PRIMARY
        curves = {algo: success_curves(folder, algo, env_id, after_warmup, protocol) for algo in algos}
        for step in steps:
            at = {algo: rates_at(runs, step, X_AXIS[after_warmup]) for algo, runs in curves.items()}
            for algo, rates in at.items():
                mean, iqm = mean_estimate(rates), iqm_estimate(rates)
                tables["scores"].append(dict(zip(SCORE_COLUMNS, (algo, name, step, len(rates), *mean, *iqm))))
            for x in algos:
                for y in algos:
                    if x != y:
                        estimate = improvement_estimate(at[x], at[y])
                        tables["improvement"].append(dict(zip(IMPROVEMENT_COLUMNS, (x, y, name, step, *estimate))))
        for algo, runs in curves.items():
            tables["first_success"] += [_first_success_row(algo, name, curve) for curve in runs]
    return tables


def _first_success_row(algo: str, protocol: str, curve: SuccessCurve) -> dict:
    return dict(zip(FIRST_SUCCESS_COLUMNS, (algo, protocol, curve.seed, curve.run.name, first_success(curve.steps, curve.rates),
                                            int(curve.steps[-1]) if curve.steps.size else None)))


def output_paths(out: str | os.PathLike) -> dict[str, Path]:
    """Table name -> file: ``<out>.csv``, ``<out>_improvement.csv``, ``<out>_first_success.csv``
    (``out`` with or without ``.csv``)."""
    out = Path(out)
    stem = out.with_suffix("") if out.suffix == ".csv" else out
    return {"scores": Path(f"{stem}.csv"), "improvement": Path(f"{stem}_improvement.csv"),
            "first_success": Path(f"{stem}_first_success.csv")}


def write_tables(tables: dict[str, list[dict]], out: str | os.PathLike) -> dict[str, Path]:
    """Write the tables of :func:`compare` as CSV (:func:`output_paths`; an empty cell for None)."""
    columns = {"scores": SCORE_COLUMNS, "improvement": IMPROVEMENT_COLUMNS, "first_success": FIRST_SUCCESS_COLUMNS}
    paths = output_paths(out)
    for name, path in paths.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=columns[name])
            writer.writeheader()
            writer.writerows({key: "" if value is None else value for key, value in row.items()} for row in tables[name])
    return paths


def _aligned(lines: list[tuple[str, ...]]) -> str:
    widths = [max(len(line[i]) for line in lines) for i in range(len(lines[0]))]
    return "\n".join("  ".join(cell.ljust(width) for cell, width in zip(line, widths)).rstrip() for line in lines)


def format_tables(tables: dict[str, list[dict]]) -> str:
    """The tables as aligned text: ``estimate [ci_low, ci_high]`` cells, ``never (to <last step>)``
    for a run without a positive success rate."""

    def interval(point: float, low: float, high: float) -> str:
        return f"{point:.2f} [{low:.2f}, {high:.2f}]"

    scores = [("algo", "protocol", "step", "seeds", "mean [95% CI]", "IQM [95% CI]")] + [
        (r["algo"], r["protocol"], str(r["step"]), str(r["n_seeds"]), interval(r["mean"], r["mean_ci_low"], r["mean_ci_high"]),
         interval(r["iqm"], r["iqm_ci_low"], r["iqm_ci_high"])) for r in tables["scores"]
    ]
    improvement = [("X", "Y", "protocol", "step", "P(X > Y) [95% CI]")] + [
        (r["algo_x"], r["algo_y"], r["protocol"], str(r["step"]), interval(r["probability"], r["ci_low"], r["ci_high"]))
        for r in tables["improvement"]
    ]
    first = [("algo", "protocol", "seed", "run", "first success")] + [
        (r["algo"], r["protocol"], "-" if r["seed"] is None else str(r["seed"]), r["run"],
         f"never (to {r['last_step']})" if r["first_success_step"] is None else str(r["first_success_step"]))
        for r in tables["first_success"]
    ]
    return "\n\n".join(_aligned(table) for table in (scores, improvement, first))
