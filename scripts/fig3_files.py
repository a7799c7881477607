"""The files of the Fig. 3 pages (``scripts/fig3_results.py``): the paper's points per panel
(:data:`PAPERS`), a zoo run or an authors'-loop CSV collected into them (:func:`collect`,
:func:`collect_authors_code`), and the curves read back from them (:func:`curves`, :func:`episodes`,
:func:`over_seeds`)."""

from __future__ import annotations

import csv
import functools
import re
from pathlib import Path
from typing import NamedTuple, Optional

import numpy as np
import yaml

from envs.layouts import CELL_SIZE
from sb3_hrl2e.zoo.runs import (
    TrainingEpisodes,
    evaluation_history,
    machines,
    seed_of,
    training_episodes,
)


class Paper(NamedTuple):
    """A panel of the paper's Fig. 3 with success against steps: ``key``, its name in file and
    column names (``fig3a``), ``figure``, in titles and tables (``Fig. 3(a)``), the same two of the
    task's panel of training episode returns (``returns_key``, ``returns_figure``), and ``points``:
    per algorithm, steps after the 1e5 random steps -> the success rate the panel shows there."""

    key: str
    figure: str
    returns_key: str
    returns_figure: str
    points: dict[str, dict[int, float]]


# The HRL2E paper's Fig. 3(a) (AntMaze success rate) and 3(b) (AntPush), each a mean of 5 seeds, read
# off by eye from the authors' published figure (github qin-you/HRL2E, readme_data/results.png); x =
# steps after the 1e5 random steps. Approximate to about +-0.03. On AntPush HIRO stays at about 0 up
# to 420k, drawn as 0 at HRL2E's points; HAC stays at or below 0.04 throughout, drawn as 0.04 (an
# upper bound, not a reading) at the points of the other two curves.
PAPERS = {
    "fig3a": Paper("fig3a", "Fig. 3(a)", "fig3c", "Fig. 3(c)", {
        "hrl2e": {70_000: 0.0, 140_000: 0.15, 210_000: 0.51, 280_000: 0.81, 350_000: 0.79, 420_000: 0.84, 490_000: 0.90},
        "hiro": {140_000: 0.0, 210_000: 0.02, 280_000: 0.15, 350_000: 0.26, 420_000: 0.30, 490_000: 0.32, 630_000: 0.47},
        "hac": {210_000: 0.0, 280_000: 0.08, 350_000: 0.31, 420_000: 0.72, 490_000: 0.89},
    }),
    "fig3b": Paper("fig3b", "Fig. 3(b)", "fig3d", "Fig. 3(d)", {
        "hrl2e": {210_000: 0.01, 280_000: 0.08, 350_000: 0.18, 420_000: 0.23},
        "hiro": {210_000: 0.0, 280_000: 0.0, 350_000: 0.0, 420_000: 0.0, 560_000: 0.10},
        "hac": {210_000: 0.04, 280_000: 0.04, 350_000: 0.04, 420_000: 0.04, 560_000: 0.04},
    }),
}
#: the panel each task's success was measured in, the default of ``--paper``
PAPER_OF_TASK = {"hrl2e/AntMazeHRL2E-v0": "fig3a", "hrl2e/AntPush-v0": "fig3b"}
#: the algorithms of the paper's curves, in the tables' order
ALGOS = ("hrl2e", "hiro", "hac")
PROTOCOLS = ("hrl2e", "authors-replan")
#: the suffix of the algorithm in the file names of runs made before the presets took the authors'
#: four variants (code at commit 6326ba2): ``hrl2e-earlier_seed0.csv``
EARLIER = "-earlier"
#: the authors' own training loop on our env: compared with our HRL2E
AUTHORS_CODE = "authors-code"
#: per algorithm with curves, in the tables' order: its name in the tables and the algorithm whose
#: paper curve it is compared with; ``authors-code-earlier`` is round D's run of their loop, shorter
#: and from a random start (not their runs' start), kept apart as the earlier preset's runs are
ROWS = ({algo: (algo.upper(), algo) for algo in ALGOS} | {AUTHORS_CODE: ("HRL2E, the authors' code", "hrl2e")}
        | {f"{algo}{EARLIER}": (f"{algo.upper()}, earlier preset", algo) for algo in ("hrl2e", "hiro")}
        | {f"{AUTHORS_CODE}{EARLIER}": ("HRL2E, the authors' code, earlier run (random start)", "hrl2e")})
#: the algorithm part of the names of runs that start from another seed's networks (``init_seed``,
#: issue 39's crossing runs, ``hrl2e_init1_seed0.csv``): drawn by scripts/crossing_results.py, not here
CROSSING = re.compile(r"(.+)_init(\d+)")
EPISODE_COLUMNS = ("episode", "end_step", "return", "length", "success")
#: the columns of a run's ``<algo>_seed<N>.csv``
CSV_COLUMNS = ("step", "success_hrl2e", "success_authors_replan", "mean_return", "closest_distance")
#: its further columns on a task with a movable block (AntPush): the mean over the episodes of the
#: block's distance from its start at the episode's end, the share of episodes it left its cell in,
#: and the share it went aside in (:func:`aside_share`; empty for evaluations that did not record it)
BLOCK_COLUMNS = ("block_distance", "block_moved_share", "block_aside_share")
#: the least move of the block along x that :func:`aside_share` counts, an eighth of a cell
ASIDE_PUSH = CELL_SIZE / 8


def collect(run: Path, algo: str, out: Path, name: Optional[str] = None) -> str:
    """Write the CSVs and the evaluations of one run under ``out`` as ``name`` (default
    ``<algo>_seed<N>``, N its ``--seed``); returns the name."""
    seed = seed_of(run)
    if seed is None:
        raise ValueError(f"{run} has no <env>/args.yml to read its seed from")
    name = name or f"{algo}_seed{seed}"
    histories = {}
    for protocol in PROTOCOLS:
        try:
            histories[protocol] = evaluation_history(run, None if protocol == "hrl2e" else protocol)
        except FileNotFoundError:
            continue
        suffix = "" if protocol == "hrl2e" else f"_{protocol}"
        np.savez(out / f"{name}_evaluations{suffix}.npz", **histories[protocol])
    write_csv(out / f"{name}.csv", histories)
    try:
        write_episodes(out / f"{name}_episodes.csv", training_episodes(run))
    except FileNotFoundError as error:
        print(f"{name}: no training episodes ({error})")
    computed_on = machines(run)
    if any(part["machine"] for part in computed_on):
        (out / f"{name}_machine.yml").write_text(yaml.safe_dump(computed_on, sort_keys=False))
    main = histories["hrl2e"]
    print(f"{name}: {len(main['timesteps'])} evaluations up to step {int(main['timesteps'][-1])}, protocols {sorted(histories)}")
    return name


def collect_authors_code(path: Path, seed: int, out: Path) -> str:
    """File the CSV of the authors' loop (``run_authors.py --out``: ``step,success_rate,wall_s``, one
    row per run of their ``evaluate()``, their step counter one past ours) as ``authors-code_seed<N>.csv``
    (``step,success_authors_replan,wall_s``) under ``out``; returns its name.

    :raises ValueError: for another header, or an evaluation missing or repeated (a continuation
        that went wrong), before anything is written
    """
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows or list(rows[0]) != ["step", "success_rate", "wall_s"]:
        raise ValueError(f"{path}: expected the authors' loop's CSV with the header step,success_rate,wall_s "
                         f"(run_authors.py --out), got {list(rows[0]) if rows else 'no rows'}")
    steps = np.array([int(r["step"]) - 1 for r in rows])
    check_evaluation_steps(str(path), steps)
    name = f"{AUTHORS_CODE}_seed{seed}"
    with open(out / f"{name}.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["step", "success_authors_replan", "wall_s"])
        writer.writerows([step, r["success_rate"], r["wall_s"]] for step, r in zip(steps.tolist(), rows))
    print(f"{name}: {len(rows)} evaluations up to step {steps[-1]}")
    return name


def write_csv(path: Path, histories: dict[str, dict[str, np.ndarray]]) -> None:
    """``<name>.csv``: a row per evaluation under the ``hrl2e`` protocol (:data:`CSV_COLUMNS`), on a
    task with a movable block also :data:`BLOCK_COLUMNS` and, where the run evaluated ``authors-replan``,
    their :func:`column` under it (empty at a step that protocol did not evaluate)."""
    main = histories["hrl2e"]
    replan = histories.get("authors-replan", {"timesteps": np.zeros(0)})
    replan_at = {step: i for i, step in enumerate(replan["timesteps"].tolist())}
    block, replan_block = "block_distances" in main, "block_distances" in replan

    def where_the_block_ended(history: dict, i: Optional[int]) -> list:
        if i is None:
            return ["", "", ""]
        aside = aside_share(history["block_displacements"][i]) if "block_displacements" in history else None
        return [csv_cell(history["block_distances"][i].mean(), 2), float(history["block_moved"][i].mean()), csv_cell(aside)]

    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        replan_columns = tuple(column(quantity, "authors-replan") for quantity in BLOCK_COLUMNS)
        writer.writerow(CSV_COLUMNS + (BLOCK_COLUMNS if block else ()) + (replan_columns if replan_block else ()))
        for i, step in enumerate(main["timesteps"].tolist()):
            closest = main["closest_distances"][i].mean() if "closest_distances" in main else None
            j = replan_at.get(step)
            row = [int(step), float(main["successes"][i].mean()), "" if j is None else csv_cell(replan["successes"][j].mean()),
                   round(float(main["results"][i].mean()), 1), csv_cell(closest, 2)]
            if block:
                row += where_the_block_ended(main, i)
            if replan_block:
                row += where_the_block_ended(replan, j)
            writer.writerow(row)


def aside_share(displacements: np.ndarray) -> Optional[float]:
    """The share of an evaluation's episodes whose block was pushed aside: its centre moved at least
    :data:`ASIDE_PUSH` along x, across the line on which the start, the block and the target of
    AntPush (and AntFall) lie, and further along x than along y (so not mainly ahead). A push that
    small already counts because on AntPush it opens a gap between the block and the corridor's
    edge that the ant gets through; it need not reach a side room. ``displacements`` (episodes, 2):
    the block's (x, y) from its start; None when they are NaN (an evaluation made before they were
    recorded)."""
    if np.isnan(displacements).any():
        return None
    across, ahead = np.abs(displacements[:, 0]), np.abs(displacements[:, 1])
    return float(np.mean((across >= ASIDE_PUSH) & (across > ahead)))


def write_episodes(path: Path, episodes: TrainingEpisodes) -> None:
    """``<name>_episodes.csv``: one row per training episode (:data:`EPISODE_COLUMNS`; success empty
    where the monitor did not record it)."""
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(EPISODE_COLUMNS)
        rows = zip(episodes.end_steps, episodes.returns, episodes.lengths, episodes.successes)
        for i, (end, ret, length, success) in enumerate(rows, 1):
            writer.writerow([i, int(end), round(float(ret), 3), int(length), "" if np.isnan(success) else int(success)])


def csv_cell(value: Optional[float], digits: Optional[int] = None) -> str:
    if value is None:
        return ""
    return str(round(float(value), digits) if digits is not None else float(value))


def paper_for(env_id: str, name: Optional[str] = None) -> Paper:
    """The panel ``name`` of :data:`PAPERS`, or with none the one of ``env_id``'s task (:data:`PAPER_OF_TASK`).

    :raises ValueError: naming the panels, for an unknown ``name`` or, with none, a task the paper has no panel of
    """
    if name is None:
        if env_id not in PAPER_OF_TASK:
            raise ValueError(f"the paper has no success panel of {env_id} (it has {PAPER_OF_TASK}): pass --paper, one of "
                             f"{sorted(PAPERS)}")
        name = PAPER_OF_TASK[env_id]
    if name not in PAPERS:
        raise ValueError(f"unknown paper panel {name!r}: expected one of {sorted(PAPERS)}")
    return PAPERS[name]


def check_evaluation_steps(name: str, steps: np.ndarray, every: int = 10_000) -> None:
    """Raise ``ValueError`` naming the file and the step unless its evaluations follow one another
    every ``every`` steps: a run continued from a checkpoint must neither miss nor repeat one."""
    for before, after in zip(steps[:-1], steps[1:]):
        if after != before + every:
            what = f"{after} repeated" if after <= before else f"{before + every} missing (next: {after})"
            raise ValueError(f"{name}: evaluations must come every {every} steps; {what}")


def column(quantity: str, protocol: str) -> str:
    """The column of a run's CSV holding ``quantity`` (``success``, or one of :data:`BLOCK_COLUMNS`)
    under ``protocol``: ``success_hrl2e``, ``block_distance``, ``block_distance_authors_replan``."""
    suffix = protocol.replace("-", "_")
    if quantity == "success":
        return f"success_{suffix}"
    return quantity if protocol == "hrl2e" else f"{quantity}_{suffix}"


def read_curve(path: Path, quantity: str = "success") -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """protocol -> (environment steps, ``quantity``: the success rate by default) of one run's
    ``<name>.csv``, for the protocols it has it under."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    per_protocol = {}
    for protocol in PROTOCOLS:
        name = column(quantity, protocol)
        points = [(int(r["step"]), float(r[name])) for r in rows if r.get(name)]
        if points:
            per_protocol[protocol] = tuple(map(np.array, zip(*points)))
    return per_protocol


def curves(out: Path, quantity: str = "success") -> dict[tuple[str, int], dict[str, tuple[np.ndarray, np.ndarray]]]:
    """(algo, seed) -> protocol -> (environment steps, ``quantity``: the success rate by default),
    from the CSVs under ``out``."""
    found = {}
    for path in sorted(out.glob("*_seed*.csv")):
        match = re.fullmatch(r"(.+)_seed(\d+)\.csv", path.name)
        if match is None or CROSSING.fullmatch(match.group(1)):  # <name>_train.csv (fig3_diagnostics.py), crossing runs
            continue
        per_protocol = read_curve(path, quantity)
        if match.group(1) == AUTHORS_CODE:  # continued across stretches (run_authors.py --resume)
            for steps, _ in per_protocol.values():
                check_evaluation_steps(path.name, steps)
        if per_protocol or quantity == "success":
            found[(match.group(1), int(match.group(2)))] = per_protocol
    return found


def episodes(out: Path) -> dict[tuple[str, int], np.ndarray]:
    """(algo, seed) -> the returns of its training episodes in order, from the ``*_episodes.csv`` under ``out``."""
    found = {}
    for path in sorted(out.glob("*_seed*_episodes.csv")):
        match = re.fullmatch(r"(.+)_seed(\d+)_episodes\.csv", path.name)
        if CROSSING.fullmatch(match.group(1)):
            continue
        with open(path) as f:
            found[(match.group(1), int(match.group(2)))] = np.array([float(row["return"]) for row in csv.DictReader(f)])
    return found


def is_earlier(algo: str) -> bool:
    """Whether ``algo`` names runs of the earlier preset (left out of everything over seeds)."""
    return algo.endswith(EARLIER)


def over_seeds(found: dict, warmup: int) -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray, list[int]]]:
    """(algo, protocol) -> (steps after the warm-up (E,), success rates (n_seeds, E), seeds) at the
    evaluations every seed of it reached, for every algorithm but the earlier preset's."""
    by = {}
    for (algo, seed), per_protocol in sorted(found.items()):
        if not is_earlier(algo):
            for protocol, curve in per_protocol.items():
                by.setdefault((algo, protocol), {})[seed] = curve
    result = {}
    for key, seeds in by.items():
        steps = functools.reduce(np.intersect1d, [s[s >= warmup] for s, _ in seeds.values()])
        rates = np.stack([r[np.isin(s, steps)] for s, r in seeds.values()])
        result[key] = (steps - warmup, rates, sorted(seeds))
    return result
