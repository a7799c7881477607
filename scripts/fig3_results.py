"""The HRL2E paper's Fig. 3 experiments, AntMaze in ``docs/results/fig3/`` and AntPush in
``docs/results/antpush/``: collect zoo runs, then redraw the figures and the tables against the
paper's panel of the task (:data:`PAPERS`) from every run collected so far.

    python scripts/fig3_results.py -f /tmp/fig3-runs --env AntMazeHRL2E --algos hrl2e hiro --out docs/results/fig3
    python scripts/fig3_results.py --out docs/results/fig3        # only redraw, from the files there
    python scripts/fig3_results.py --authors-code 0=/tmp/authors-runs/seed0.csv --out docs/results/fig3
    python scripts/fig3_results.py -f /tmp/push-runs --env AntPush --algos hrl2e hiro hac --out docs/results/antpush

The paper's points are those of the task's panel, Fig. 3(a) for AntMazeHRL2E and Fig. 3(b) for
AntPush (:data:`PAPER_OF_TASK`); ``--paper`` picks another. Below, ``<s>`` is the panel's name in
file names (``fig3a``, ``fig3b``) and ``<r>`` that of the task's panel of episode returns
(``fig3c``, ``fig3d``).

Collecting (``-f``): per run ``<algo>_seed<N>.csv`` with ``step,success_hrl2e,success_authors_replan,
mean_return,closest_distance`` (step = environment steps since the start, random phase included;
return and closest distance are the episode means under the ``hrl2e`` protocol; an empty cell where
a protocol was not evaluated) and, on a task with a movable block (AntPush), ``block_distance,
block_moved_share`` (under ``hrl2e``: the block's mean distance from its start at the episodes' end,
the share of episodes in which it left its cell; the same two under ``authors-replan`` as
``block_distance_authors_replan,block_moved_share_authors_replan``), its evaluations, ``<algo>_seed<N>_evaluations.npz`` and
``<algo>_seed<N>_evaluations_authors-replan.npz``, and its training episodes from the run's SB3
Monitor file, ``<algo>_seed<N>_episodes.csv`` with ``episode,end_step,return,length,success``
(all joined across ``-i`` continuations, :mod:`sb3_hrl2e.zoo.runs`), and, where its run folders
recorded it, ``<algo>_seed<N>_machine.yml``: per run folder of the chain, the step it began at and
the machine it computed on (:func:`sb3_hrl2e.zoo.runs.machines`). The authors' own loop's CSVs
(``--authors-code SEED=CSV``, :func:`collect_authors_code`) are filed as ``authors-code_seed<N>.csv``
(``step,success_authors_replan,wall_s``, their ``evaluate()``) and drawn too. Runs of the earlier preset (code 6326ba2), and round D's run of the authors' loop from a random
start (``authors-code-earlier_seed1.csv``), are filed as ``<algo>-earlier_seed<N>...``: they are drawn
and tabulated per seed, labelled, and left out of every figure and number over seeds. Runs that
start from another seed's networks (``<algo>_init<I>_seed<N>...``) are left to
``scripts/crossing_results.py``.

Redrawing, x = steps after the random warm-up (the paper's axis; the warm-up is the zoo entry's
``learning_starts``):

- ``<s>_success.png``/``.svg``: Fig. 3(a) or 3(b) over seeds, one panel per protocol, per algorithm
  the mean success rate with its 95 % bootstrap band (:func:`sb3_hrl2e.zoo.metrics.mean_band`, over
  the evaluations every seed reached), and the paper's points;
- ``<s>_seeds.png``/``.svg``: the same panels with one line per seed;
- ``<r>_return.png``/``.svg``: Fig. 3(c) or 3(d), the training episode return against episodes, per
  algorithm the mean over seeds with its 95 % band (over the episodes every seed reached;
  ``--smooth`` averages each run over a window of episodes first);
- ``comparison.csv`` / ``comparison.md``: every (algo, seed, protocol) at the paper's points (the
  markdown table of ``docs/results/fig3/rounds.md``);
- ``statistics.csv`` / ``statistics.md``: per algorithm and protocol at its paper's points, over the
  seeds that reached the point (the markdown only where one did): mean and IQM with 95 % bootstrap CIs, and P(HRL2E > algorithm)
  with its CI (Agarwal et al., NeurIPS 2021; :mod:`sb3_hrl2e.zoo.metrics`);
- ``first_success.csv`` / ``first_success.md``: per run and protocol, the first evaluation with a
  positive success rate (the paper's headline metric), or none up to its last evaluation;
- ``block.csv`` / ``block.md``, on a task with a movable block: where the block ended, per run and
  protocol (:func:`block_table`);
- ``README.md`` and ``rounds.md`` (the results page and its round log), where ``--out`` has them:
  their copies of the three markdown tables are replaced by the new ones (each found by the start
  of its header line; the text around them is left as it is).
"""

from __future__ import annotations

import argparse
import csv
import functools
import re
from pathlib import Path
from typing import NamedTuple, Optional

import numpy as np
import yaml

import envs
from sb3_hrl2e.zoo import register
from sb3_hrl2e.zoo.runs import TrainingEpisodes, evaluation_history, final_runs, machines, seed_of, training_episodes
from sb3_hrl2e.zoo.metrics import first_success, improvement_estimate, iqm_estimate, mean_estimate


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
COLOURS = {"hrl2e": "tab:red", "hiro": "tab:blue", "hac": "tab:purple", AUTHORS_CODE: "tab:green"}
EPISODE_COLUMNS = ("episode", "end_step", "return", "length", "success")
#: the columns of a run's ``<algo>_seed<N>.csv``
CSV_COLUMNS = ("step", "success_hrl2e", "success_authors_replan", "mean_return", "closest_distance")
#: its further columns on a task with a movable block (AntPush): the mean over the episodes of the
#: block's distance from its start at the episode's end, and the share of episodes it left its cell in
BLOCK_COLUMNS = ("block_distance", "block_moved_share")
#: the pages of ``--out`` that show the tables: the results page and its round log
PAGES = ("README.md", "rounds.md")
#: the first columns of ``block.md`` (:func:`block_table`), whose header starts the pages' copy
BLOCK_TABLE_HEADER = ("algo", "seed", "protocol", "first push")
#: the tables the pages show: the file each is redrawn in, and the start of its header line
PAGE_TABLES = {
    "statistics.md": "| algo | protocol | steps after the warm-up |",
    "first_success.md": "| algo | protocol | seed ",
    "comparison.md": "| algo | steps after the warm-up | env steps |",
}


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
        return ["", ""] if i is None else [csv_cell(history["block_distances"][i].mean(), 2), float(history["block_moved"][i].mean())]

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


def label(algo: str, seed: int) -> str:
    if algo.removesuffix(EARLIER) == AUTHORS_CODE:
        return f"the authors' code, seed {seed}" + (" (earlier run, random start)" if is_earlier(algo) else "")
    return f"{algo.removesuffix(EARLIER).upper()} seed {seed}" + (" (earlier preset)" if is_earlier(algo) else "")


def colour(algo: str) -> str:
    return COLOURS.get(AUTHORS_CODE if algo.removesuffix(EARLIER) == AUTHORS_CODE else ROWS.get(algo, ("", algo))[1], "k")


def _seeds(seeds: list[int]) -> str:
    return f"seed{'s' * (len(seeds) > 1)} {', '.join(map(str, seeds))}"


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


def new_figure(n_panels: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(1, n_panels, figsize=(5.5 * n_panels, 4), sharey=True, squeeze=False)


def save_figure(fig, out: Path, name: str) -> None:
    """``<name>.png`` and ``.svg``; the same figure gives the same bytes (no date, fixed SVG ids),
    so a redraw from unchanged files leaves git nothing to commit."""
    import matplotlib

    fig.tight_layout()
    with matplotlib.rc_context({"svg.hashsalt": name}):
        fig.savefig(out / f"{name}.png", dpi=150)
        fig.savefig(out / f"{name}.svg", dpi=150, metadata={"Date": None})
    print(f"wrote {out}/{name}.png and .svg")


def _papers_points(ax, algos: set[str], paper: Paper) -> None:
    for algo, points in paper.points.items():
        if algo in algos:
            ax.plot(list(points), list(points.values()), "o--", color=colour(algo), mfc="white",
                    label=f"paper, {algo.upper()} (mean of 5)")


def success_axes(fig, axes, env_id: str, title: str) -> None:
    for ax, protocol in zip(axes, PROTOCOLS):
        ax.set_title(f"{protocol!r} protocol")
        ax.set_xlabel("steps after the random warm-up (the paper's x axis)")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:  # none in a folder with no runs yet
            ax.legend(loc="upper left", fontsize=7)
    axes[0].set_ylabel("success rate (20 deterministic episodes)")
    axes[0].set_ylim(-0.03, 1.03)
    fig.suptitle(f"{title} on {env_id}")


def plot_seeds(found: dict, warmup: int, env_id: str, out: Path, paper: Paper):
    """``<s>_seeds``: one line per seed and protocol, and the ``paper``'s points. Returns the figure."""
    fig, (axes,) = new_figure(len(PROTOCOLS))
    for ax, protocol in zip(axes, PROTOCOLS):
        for (algo, seed), per_protocol in sorted(found.items()):
            if protocol in per_protocol:
                steps, rates = per_protocol[protocol]
                keep = steps >= warmup
                style = ":" if is_earlier(algo) else ("-", "-.")[seed % 2 == 0]
                ax.plot(steps[keep] - warmup, rates[keep], style, color=colour(algo), alpha=0.4 + 0.2 * (seed % 3),
                        label=label(algo, seed))
        _papers_points(ax, {ROWS[a][1] for a, _ in found if a in ROWS}, paper)
    success_axes(fig, axes, env_id, f"{paper.figure}, every seed,")
    save_figure(fig, out, f"{paper.key}_seeds")
    return fig


def plot_means(found: dict, warmup: int, env_id: str, out: Path, paper: Paper):
    """``<s>_success``: per algorithm and protocol the mean over seeds with its 95 % bootstrap
    band, and the ``paper``'s points. Returns the figure."""
    from sb3_hrl2e.zoo.plots import draw_mean

    fig, (axes,) = new_figure(len(PROTOCOLS))
    means = over_seeds(found, warmup)
    for ax, protocol in zip(axes, PROTOCOLS):
        for algo in ROWS:
            if (algo, protocol) in means:
                steps, rates, seeds = means[(algo, protocol)]
                draw_mean(ax, steps, rates, f"{ROWS[algo][0]} ({_seeds(seeds)})", ci=True, limits=(0, 1),
                          color=colour(algo))
        _papers_points(ax, {ROWS[algo][1] for algo, _ in means}, paper)
    success_axes(fig, axes, env_id, f"{paper.figure}, mean over seeds and its 95% bootstrap CI,")
    save_figure(fig, out, f"{paper.key}_success")
    return fig


def plot_returns(returns: dict[tuple[str, int], np.ndarray], env_id: str, out: Path, paper: Paper, smooth: int = 1):
    """``<r>_return``: the ``paper``'s panel of the training episode return (Fig. 3(c) or 3(d)), per
    algorithm the mean over seeds against episodes (over the episodes every seed reached), with its
    95 % bootstrap band; each run first averaged over ``smooth`` episodes (a trailing window; 1: as
    recorded). Returns the figure."""
    from sb3_hrl2e.zoo.plots import draw_mean

    if smooth < 1:
        raise ValueError(f"--smooth must be a number of episodes >= 1, got {smooth}")
    fig, ((ax,),) = new_figure(1)
    for algo in ROWS:
        runs = {seed: r for (a, seed), r in returns.items() if a == algo and len(r) >= smooth}
        if not runs:
            continue
        window = np.ones(smooth) / smooth
        curves = [np.convolve(r, window, mode="valid") for r in runs.values()]
        length = min(map(len, curves))
        x = np.arange(smooth, smooth + length)
        draw_mean(ax, x, np.stack([c[:length] for c in curves]), f"{ROWS[algo][0]} ({_seeds(sorted(runs))})",
                  ci=True, color=colour(algo))
    ax.set_xlabel("training episodes")
    ax.set_ylabel("episode return" + (f" (mean of the last {smooth} episodes)" if smooth > 1 else ""))
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=7, title="mean over seeds, 95% bootstrap CI", title_fontsize=7)
    ax.set_title(f"{paper.returns_figure}: training episode return\non {env_id}")
    save_figure(fig, out, f"{paper.returns_key}_return")
    return fig


def papers_curve(algo: str, paper: Paper) -> dict[int, float]:
    """The ``paper``'s points an algorithm is compared with (the authors' code: HRL2E's)."""
    return paper.points[ROWS[algo][1]]


def at_papers_points(found: dict, warmup: int, paper: Paper) -> dict[tuple[str, int, str, int], Optional[float]]:
    """(algo, seed, protocol, steps after the warm-up) -> our success rate at each of the paper's
    points (``None``: not reached), for every curve in ``found``."""
    points = {}
    for (algo, seed), per_protocol in sorted(found.items()):
        for protocol, (steps, rates) in per_protocol.items():
            at = dict(zip(steps.tolist(), rates.tolist()))
            for x in papers_curve(algo, paper):
                points[(algo, seed, protocol, x)] = at.get(x + warmup)
    return points


def comparison(found: dict, warmup: int, out: Path, paper: Paper) -> None:
    """``comparison.csv``: our success rate at each of the ``paper``'s points (empty: not reached)."""
    with open(out / "comparison.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["algo", "seed", "protocol", "steps_after_warmup", "env_steps", f"paper_{paper.key}", "ours"])
        for (algo, seed, protocol, x), ours in at_papers_points(found, warmup, paper).items():
            writer.writerow([algo, seed, protocol, x, x + warmup, papers_curve(algo, paper)[x], csv_cell(ours)])
    print(f"wrote {out}/comparison.csv")


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    return "\n".join(lines + ["| " + " | ".join(cells) + " |" for cells in rows]) + "\n"


def table(found: dict, warmup: int, out: Path, paper: Paper) -> None:
    """``comparison.md``: the ``paper``'s points in rows, each (seed, protocol) of ours in a column;
    "not reached" past a run's last evaluation, "-" where the algorithm has no run of that seed. The
    authors' code and the earlier preset get rows of their own after the paper's algorithms."""
    points = at_papers_points(found, warmup, paper)
    columns = sorted({(seed, protocol) for _, seed, protocol, _ in points}, key=lambda c: (c[0], PROTOCOLS.index(c[1])))
    header = ["algo", "steps after the warm-up", "env steps", f"paper, {paper.figure}"]
    header += [f"seed {seed}, `{protocol}`" for seed, protocol in columns]
    rows = []
    ran = {algo for algo, _ in found}
    for algo, (name, _) in ROWS.items():
        if algo not in ran:
            continue
        for x, rate in papers_curve(algo, paper).items():
            cells = [name, f"{x // 1000}k", f"{(x + warmup) // 1000}k", f"{rate:.2f}"]
            for seed, protocol in columns:
                key = (algo, seed, protocol, x)
                cells.append("-" if key not in points else "not reached" if points[key] is None else f"{points[key]:.2f}")
            rows.append(cells)
    (out / "comparison.md").write_text(markdown_table(header, rows))
    print(f"wrote {out}/comparison.md")


def statistics_columns(paper: Paper) -> tuple[str, ...]:
    """The columns of ``statistics.csv``; ``paper_<s>`` is the ``paper``'s success rate at the point."""
    return ("algo", "protocol", "steps_after_warmup", "env_steps", f"paper_{paper.key}", "n_seeds", "seeds_run", "mean",
            "mean_ci_low", "mean_ci_high", "iqm", "iqm_ci_low", "iqm_ci_high", "p_hrl2e_better", "p_ci_low", "p_ci_high")


def statistics(found: dict, warmup: int, paper: Paper) -> list[dict]:
    """Per algorithm (but the earlier preset's), protocol and ``paper``'s point: :func:`statistics_columns`
    over the seeds that reached the point (``n_seeds`` of the ``seeds_run``; None where none did), and
    P(HRL2E > algorithm) against HRL2E's seeds there (None for HRL2E itself, or where either has none)."""
    points = at_papers_points(found, warmup, paper)
    scores: dict[tuple[str, str, int], list[float]] = {}
    for (algo, _, protocol, x), rate in points.items():
        if not is_earlier(algo):
            scores.setdefault((algo, protocol, x), []).extend([] if rate is None else [rate])
    seeds_run = {(algo, protocol): len(seeds) for (algo, protocol), (_, _, seeds) in over_seeds(found, warmup).items()}
    rows = []
    for algo in ROWS:
        for protocol in PROTOCOLS:
            for x, rate in papers_curve(algo, paper).items():
                if (algo, protocol, x) not in scores:
                    continue
                ours, hrl2e = scores[(algo, protocol, x)], scores.get(("hrl2e", protocol, x), [])
                mean = mean_estimate(ours) if ours else (None,) * 3
                iqm = iqm_estimate(ours) if ours else (None,) * 3
                better = improvement_estimate(hrl2e, ours) if ours and hrl2e and algo != "hrl2e" else (None,) * 3
                rows.append(dict(zip(statistics_columns(paper), (algo, protocol, x, x + warmup, rate, len(ours),
                                                          seeds_run[(algo, protocol)], *mean, *iqm, *better))))
    return rows


def statistics_table(found: dict, warmup: int, out: Path, paper: Paper) -> None:
    """``statistics.csv`` (:func:`statistics`; empty cells for None) and ``statistics.md``, which
    leaves out the points no seed reached."""
    rows = statistics(found, warmup, paper)
    with open(out / "statistics.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=statistics_columns(paper))
        writer.writeheader()
        writer.writerows({key: "" if value is None else value for key, value in row.items()} for row in rows)

    def interval(row: dict, name: str, low: str, high: str) -> str:
        return "-" if row[name] is None else f"{row[name]:.2f} [{row[low]:.2f}, {row[high]:.2f}]"

    header = ["algo", "protocol", "steps after the warm-up", f"paper, {paper.figure}", "seeds", "mean [95% CI]", "IQM [95% CI]",
              "P(HRL2E > algo) [95% CI]"]
    cells = [[ROWS[r["algo"]][0], f"`{r['protocol']}`", f"{r['steps_after_warmup'] // 1000}k", f"{r[f'paper_{paper.key}']:.2f}",
              f"{r['n_seeds']} of {r['seeds_run']}", interval(r, "mean", "mean_ci_low", "mean_ci_high"),
              interval(r, "iqm", "iqm_ci_low", "iqm_ci_high"), interval(r, "p_hrl2e_better", "p_ci_low", "p_ci_high")]
             for r in rows if r["n_seeds"]]
    (out / "statistics.md").write_text(markdown_table(header, cells))
    print(f"wrote {out}/statistics.csv and statistics.md")


def first_success_after(steps: np.ndarray, rates: np.ndarray, warmup: int) -> Optional[tuple[Optional[int], int]]:
    """(the first evaluation with a positive rate or None, the last evaluation), in steps after the
    warm-up, of the evaluations from the warm-up on; None when there are none."""
    keep = steps >= warmup
    if not keep.any():
        return None
    return first_success(steps[keep] - warmup, rates[keep]), int(steps[keep][-1] - warmup)


def first_success_table(found: dict, warmup: int, out: Path) -> None:
    """``first_success.csv`` (``algo,seed,protocol,first_success,last_evaluation``, steps after the
    warm-up; first_success empty: none) and ``first_success.md``: a row per algorithm and protocol,
    a column per seed ("never (to <last>)" where none), and how many seeds had one; the earlier
    preset in rows of its own."""
    firsts = {}
    for (algo, seed), per_protocol in sorted(found.items()):
        for protocol, (steps, rates) in per_protocol.items():
            if (first_and_last := first_success_after(steps, rates, warmup)) is not None:
                firsts[(algo, protocol, seed)] = first_and_last
    with open(out / "first_success.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["algo", "seed", "protocol", "first_success", "last_evaluation"])
        order = sorted(firsts, key=lambda key: (key[0], key[2], PROTOCOLS.index(key[1])))  # algo, seed, protocol
        for algo, protocol, seed in order:
            first, last = firsts[(algo, protocol, seed)]
            writer.writerow([algo, seed, protocol, "" if first is None else first, last])
    seeds = sorted({seed for _, _, seed in firsts})
    rows = []
    for algo in ROWS:
        for protocol in PROTOCOLS:
            mine = {seed: firsts[(algo, protocol, seed)] for seed in seeds if (algo, protocol, seed) in firsts}
            if not mine:
                continue
            cells = ["-" if seed not in mine else f"never (to {mine[seed][1] // 1000}k)" if mine[seed][0] is None
                     else f"{mine[seed][0] // 1000}k" for seed in seeds]
            reached = sum(first is not None for first, _ in mine.values())
            rows.append([ROWS[algo][0], f"`{protocol}`", *cells, f"{reached} of {len(mine)}"])
    header = ["algo", "protocol", *[f"seed {seed}" for seed in seeds], "seeds with a success"]
    (out / "first_success.md").write_text(markdown_table(header, rows))
    print(f"wrote {out}/first_success.csv and first_success.md")


def block_table(out: Path, warmup: int, paper: Paper) -> bool:
    """On a task with a movable block: ``block.csv`` (``algo,seed,protocol,steps_after_warmup,
    block_moved_share,block_distance`` at every evaluation after the warm-up) and ``block.md``: per
    run and protocol its first push (the first evaluation after the warm-up in which the block left
    its cell in an episode), and at each of the ``paper``'s points and at its last evaluation the
    share of episodes whose block left its cell, with the block's mean distance from its start in
    brackets ("not reached" past its last evaluation, "-" where the protocol was not evaluated). Returns whether any run had a block (no
    files are written otherwise)."""
    moved, distance = curves(out, "block_moved_share"), curves(out, "block_distance")
    if not moved:
        return False
    points = sorted({x for curve in paper.points.values() for x in curve})
    rows, lines = [], []
    for (algo, seed), per_protocol in sorted(moved.items(), key=lambda item: (list(ROWS).index(item[0][0]), item[0][1])):
        for protocol, (steps, shares) in sorted(per_protocol.items(), key=lambda item: PROTOCOLS.index(item[0])):
            keep = steps >= warmup
            x, shares, far = steps[keep] - warmup, shares[keep], distance[(algo, seed)][protocol][1][keep]
            rows += [[algo, seed, protocol, int(step), share, d] for step, share, d in zip(x, shares, far)]
            if not x.size:
                continue
            at = {int(step): f"{share:.2f} ({d:.1f})" for step, share, d in zip(x, shares, far)}
            pushed = first_success(x, shares)
            lines.append([ROWS[algo][0], str(seed), f"`{protocol}`", "never" if pushed is None else f"{pushed // 1000}k",
                          *[at.get(point, "not reached" if point > x[-1] else "-") for point in points],
                          f"{at[int(x[-1])]} at {x[-1] // 1000}k"])
    with open(out / "block.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["algo", "seed", "protocol", "steps_after_warmup", "block_moved_share", "block_distance"])
        writer.writerows(rows)
    header = [*BLOCK_TABLE_HEADER, *[f"{point // 1000}k" for point in points], "last evaluation"]
    (out / "block.md").write_text(markdown_table(header, lines))
    print(f"wrote {out}/block.csv and block.md")
    return True


def refresh_pages(out: Path, tables: dict[str, str] = PAGE_TABLES) -> None:
    """Replace each of ``tables`` (default :data:`PAGE_TABLES`: file name -> the start of its header
    line) in the :data:`PAGES` of ``out`` that show it (the lines
    from its header to the next line that is not a table row) by the file just redrawn; a table
    that no page shows is told on stdout, and the pages are otherwise kept."""
    pages = {name: (out / name).read_text().splitlines() for name in PAGES if (out / name).is_file()}
    if not pages:
        return
    for table, header in tables.items():
        shown = False
        for lines in pages.values():
            start = next((i for i, line in enumerate(lines) if line.startswith(header)), None)
            if start is None:
                continue
            end = start
            while end < len(lines) and lines[end].startswith("|"):
                end += 1
            lines[start:end] = (out / table).read_text().splitlines()
            shown = True
        if not shown:
            print(f"no page of {out} ({', '.join(pages)}) has a table starting {header!r}: {table} not copied in")
    for name, lines in pages.items():
        (out / name).write_text("\n".join(lines) + "\n")
    print(f"refreshed the tables of {', '.join(str(out / name) for name in pages)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("-f", "--folder", type=Path, help="a zoo log folder whose runs to collect (default: none, only redraw)")
    parser.add_argument("--authors-code", nargs="+", default=[], metavar="SEED=CSV",
                        help="the authors' loop's CSVs to collect (run_authors.py --out), each with its seed")
    parser.add_argument("--env", default="AntMazeHRL2E")
    parser.add_argument("--paper", choices=sorted(PAPERS),
                        help="the paper's panel to compare with (default: the task's, fig3a for AntMazeHRL2E, fig3b for AntPush)")
    parser.add_argument("--algos", nargs="+", default=["hrl2e", "hiro"])
    parser.add_argument("--out", type=Path, default=Path("docs/results/fig3"))
    parser.add_argument("--smooth", type=int, default=1, help="Fig. 3(c): average each run's returns over this many episodes")
    args = parser.parse_args()
    env_id = envs.resolve_env_id(args.env)
    try:
        paper = paper_for(env_id, args.paper)
    except ValueError as error:
        parser.error(str(error))
    args.out.mkdir(parents=True, exist_ok=True)
    if args.folder:
        for algo in args.algos:
            for run in final_runs(args.folder, algo, env_id):
                collect(run, algo, args.out)
    for spec in args.authors_code:
        seed, _, path = spec.partition("=")
        if not seed.isdigit() or not path:
            parser.error(f"--authors-code {spec!r}: expected SEED=CSV, e.g. 0=/tmp/authors-runs/seed0.csv")
        try:
            collect_authors_code(Path(path), int(seed), args.out)
        except (OSError, ValueError) as error:
            parser.error(str(error))
    warmup = int(register.entry_for(register.load_config(register.config_path("hrl2e")), env_id)["learning_starts"])
    found = curves(args.out)
    plot_means(found, warmup, env_id, args.out, paper)
    plot_seeds(found, warmup, env_id, args.out, paper)
    comparison(found, warmup, args.out, paper)
    table(found, warmup, args.out, paper)
    statistics_table(found, warmup, args.out, paper)
    first_success_table(found, warmup, args.out)
    block = block_table(args.out, warmup, paper)
    refresh_pages(args.out, PAGE_TABLES | ({"block.md": "| " + " | ".join(BLOCK_TABLE_HEADER) + " |"} if block else {}))
    returns = episodes(args.out)
    if returns:
        plot_returns(returns, env_id, args.out, paper, args.smooth)


if __name__ == "__main__":
    main()
