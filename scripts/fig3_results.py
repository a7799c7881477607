"""The HRL2E paper's Fig. 3 experiments, AntMaze in ``docs/results/fig3/`` and AntPush in
``docs/results/antpush/``: collect zoo runs, then redraw the figures and the tables against the
paper's panel of the task (:data:`PAPERS`) from every run collected so far.

    python scripts/fig3_results.py -f /tmp/fig3-runs --env AntMazeHRL2E --algos hrl2e hiro --out docs/results/fig3
    python scripts/fig3_results.py --out docs/results/fig3        # only redraw, from the files there
    python scripts/fig3_results.py --authors-code 0=/tmp/authors-runs/seed0.csv --out docs/results/fig3
    python scripts/fig3_results.py -f /tmp/push/*_seed*/ --env AntPush --algos hrl2e hiro hac --out docs/results/antpush

The paper's points are those of the task's panel, Fig. 3(a) for AntMazeHRL2E and Fig. 3(b) for
AntPush (:data:`PAPER_OF_TASK`); ``--paper`` picks another. Below, ``<s>`` is the panel's name in
file names (``fig3a``, ``fig3b``) and ``<r>`` that of the task's panel of episode returns
(``fig3c``, ``fig3d``).

Collecting (``-f``, one zoo log folder or several, each searched for every algorithm of
``--algos``, which must each have a run in one of them): per run ``<algo>_seed<N>.csv`` with ``step,success_hrl2e,success_authors_replan,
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
from pathlib import Path

from fig3_files import (
    PAPERS,
    collect,
    collect_authors_code,
    curves,
    episodes,
    paper_for,
)
from fig3_plots import plot_means, plot_returns, plot_seeds
from fig3_tables import (
    BLOCK_TABLE_HEADER,
    PAGE_TABLES,
    block_table,
    comparison,
    first_success_table,
    refresh_pages,
    statistics_table,
    table,
)

import envs
from sb3_hrl2e.zoo import register
from sb3_hrl2e.zoo.runs import final_runs


def runs_of(folder: Path, algo: str, env_id: str) -> list[Path]:
    """:func:`final_runs` of ``algo`` under one zoo log folder, none where it holds no run of it."""
    try:
        return final_runs(folder, algo, env_id)
    except FileNotFoundError:
        return []


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-f", "--folder", type=Path, nargs="+", default=[],
                        help="zoo log folders whose runs to collect, e.g. one per run (default: none, only redraw)")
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
    runs = {algo: [run for folder in args.folder for run in runs_of(folder, algo, env_id)] for algo in args.algos} if args.folder else {}
    missing = [algo for algo, found in runs.items() if not found]
    if missing:
        parser.error(f"no run of {', '.join(missing)} on {env_id} with an evaluations.npz under {', '.join(map(str, args.folder))}: "
                     "pass the -f of its 'sb3-hrl2e train', or leave it out of --algos")
    args.out.mkdir(parents=True, exist_ok=True)
    for algo, found in runs.items():
        for run in found:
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
