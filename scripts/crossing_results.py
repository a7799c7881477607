"""Issue 39's crossing experiment on the authors' AntMaze: does a run's fate follow its networks'
start or the rest of its run? Each crossing run starts HRL2E from one seed's networks
(``init_seed`` I) and runs it with another seed S (env, warm-up, exploration, sampling, gate draws),
with the preset, to 380k environment steps (1e5 random + 280k learning), under both protocols.

    python scripts/crossing_results.py -f /tmp/cross/init1_seed0 /tmp/cross/init1_seed2 --out docs/results/fig3
    python scripts/crossing_results.py --out docs/results/fig3     # only redraw, from the files there

Collecting (``-f``: zoo log folders): each HRL2E run is filed as ``hrl2e_init<I>_seed<S>...`` in the
files of ``scripts/fig3_results.py`` (I read from its ``config.yml``, S from its ``args.yml``).

A run **learned** when it has a positive success rate under either protocol at or before the
paper's 280k point (steps after the warm-up, :data:`FATE_BY`); it **did not** when it reached 280k
without one; before that, with none yet, its fate is open. The own runs of the five-seed grid
(``hrl2e_seed<N>.csv`` in the same folder) give each seed's own fate, by the same rule. The grid
(:data:`DESIGN`) pairs the start of a seed that learned with the runs of seeds that did not, and
the reverse, so each crossing run's fate follows either its start or its run:

- every one follows its start: **the start decides**;
- every one follows its run: **the run decides**;
- otherwise: **both matter**.

While runs are open, the readings the decided ones leave possible are printed (a run that follows
its run rules out that the start decides).

Redrawing (``--out``):

- ``crossing.csv``: per run and protocol ``init_seed,seed,protocol,last_evaluation,first_success,
  at_280k,fate,start_fate,run_fate`` (steps after the warm-up; empty: none);
- ``crossing.md``: a row per run of the grid (those with no files yet too), and the grid's reading printed;
  the copy of the table in ``README.md`` / ``rounds.md`` (header ``| run (`init_seed`, `seed`) |``)
  is replaced by it;
- ``crossing.png`` / ``.svg``: per protocol, the crossing runs coloured by their start, and the
  own runs of the grid's seeds in grey.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from typing import Optional

import fig3_files
import fig3_plots
import fig3_tables
import numpy as np

import envs
from sb3_hrl2e.zoo import register
from sb3_hrl2e.zoo.runs import final_runs, init_seed_of, seed_of

#: the algorithm of the crossing runs
ALGO = "hrl2e"
#: the grid of issue 39, (init_seed, seed): seed 1's start (its own run learned) with the runs of
#: seeds 0, 2 and 3 (theirs did not), and seed 0's start (did not) with the runs of seeds 1 and 4 (did)
DESIGN = ((1, 0), (1, 2), (1, 3), (0, 1), (0, 4))
#: a run's fate is decided by this many steps after the warm-up: the paper's 280k point
FATE_BY = 280_000
LEARNED, FAILED = "learned", "did not learn"
#: the start of the header line of ``crossing.md``, by which the pages' copies are found
HEADER = "| run (`init_seed`, `seed`) |"
COLOURS = {1: "tab:green", 0: "tab:orange"}
STYLES = ("-", "--", "-.", ":", (0, (3, 1, 1, 1, 1, 1)))


def collect(folder: Path, out: Path) -> list[str]:
    """File every final HRL2E run under the zoo log ``folder`` as ``hrl2e_init<I>_seed<S>`` in
    ``out``; returns their names.

    :raises ValueError: for a run that starts from its own seed's networks (not a crossing run)
    """
    names = []
    for run in final_runs(folder, ALGO, envs.resolve_env_id("AntMazeHRL2E")):
        init_seed, seed = init_seed_of(run), seed_of(run)
        if init_seed == seed:
            raise ValueError(f"{run}: init_seed {init_seed} is its seed; a crossing run starts from another seed's networks")
        names.append(fig3_files.collect(run, ALGO, out, f"{ALGO}_init{init_seed}_seed{seed}"))
    return names


def crossing_curves(out: Path) -> dict[tuple[int, int], dict[str, tuple[np.ndarray, np.ndarray]]]:
    """(init_seed, seed) -> protocol -> (environment steps, success rate), from ``out``'s
    ``hrl2e_init<I>_seed<S>.csv``."""
    found = {}
    for path in sorted(out.glob(f"{ALGO}_init*_seed*.csv")):
        algo, _, seed = path.name.removesuffix(".csv").rpartition("_seed")
        match = fig3_files.CROSSING.fullmatch(algo)
        if match is not None and seed.isdigit():  # not <name>_train.csv and the like
            found[(int(match.group(2)), int(seed))] = fig3_files.read_curve(path)
    return found


def fate(per_protocol: dict[str, tuple[np.ndarray, np.ndarray]], warmup: int) -> Optional[str]:
    """:data:`LEARNED` when a protocol scored at or before :data:`FATE_BY`, :data:`FAILED` when
    the run reached it without, None (open) before that."""
    reached = False
    for steps, rates in per_protocol.values():
        x = steps - warmup
        if np.any((x >= 0) & (x <= FATE_BY) & (rates > 0)):
            return LEARNED
        reached |= bool(np.any(x >= FATE_BY))
    return FAILED if reached else None


def reading(fates: dict[tuple[int, int], Optional[str]], own: dict[int, Optional[str]]) -> str:
    """What the grid says (the module's docstring), from the crossing runs' ``fates`` and the
    seeds' ``own`` fates. While runs of :data:`DESIGN` are open, the readings the decided ones
    leave possible: one run that follows its run already rules out that the start decides."""
    missing = sorted({seed for pair in DESIGN for seed in pair if own.get(seed) is None})
    if missing:
        return f"not known: the own runs of seeds {missing} are not decided"
    decided = {(i, s): fates[(i, s)] for i, s in DESIGN if fates.get((i, s)) is not None}
    possible = [name for name, seed_of_fate in (("the start decides", 0), ("the run decides", 1))
                if all(fate == own[pair[seed_of_fate]] for pair, fate in decided.items())]
    if len(decided) < len(DESIGN) or not possible:
        possible.append("both matter")
    if len(possible) == 1:
        return possible[0]
    return f"not known yet ({len(decided)} of {len(DESIGN)} runs decided): " + ", or ".join(possible)


def _first(per_protocol: dict, protocol: str, warmup: int) -> tuple[Optional[int], Optional[int], Optional[float]]:
    """(first success, last evaluation, success at :data:`FATE_BY`), steps after the warm-up."""
    steps, rates = per_protocol.get(protocol, (np.zeros(0), np.zeros(0)))
    first_and_last = fig3_tables.first_success_after(steps, rates, warmup)
    if first_and_last is None:
        return None, None, None
    return *first_and_last, dict(zip((steps - warmup).tolist(), rates.tolist())).get(FATE_BY)


def write_tables(found: dict, own: dict[int, Optional[str]], warmup: int, out: Path) -> str:
    """``crossing.csv`` and ``crossing.md`` (the module's docstring); returns the grid's reading."""
    fates = {pair: fate(per_protocol, warmup) for pair, per_protocol in found.items()}
    with open(out / "crossing.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["init_seed", "seed", "protocol", "last_evaluation", "first_success", "at_280k", "fate",
                         "start_fate", "run_fate"])
        for (i, s), per_protocol in sorted(found.items()):
            for protocol in fig3_files.PROTOCOLS:
                first, last, at = _first(per_protocol, protocol, warmup)
                if last is not None:
                    writer.writerow([i, s, protocol, last, "" if first is None else first, fig3_files.csv_cell(at), fates[(i, s)] or "",
                                     own.get(i) or "", own.get(s) or ""])

    def whose(seed: int) -> str:
        return f"seed {seed} ({own.get(seed) or 'open'})"

    def steps(value: Optional[int]) -> str:
        return "-" if value is None else f"{value // 1000}k"

    def rate(value: Optional[float]) -> str:
        return "-" if value is None else f"{value:.2f}"

    rows = []
    for pair in DESIGN + tuple(sorted(set(found) - set(DESIGN))):
        i, s = pair
        name = f"`{ALGO}_init{i}_seed{s}` ({i}, {s})"
        if pair not in found:
            rows.append([name, whose(i), whose(s), "no files yet", "-", "-", "-", "-"])
            continue
        firsts = [_first(found[pair], protocol, warmup) for protocol in fig3_files.PROTOCOLS]
        last = max((last for _, last, _ in firsts if last is not None), default=None)
        fates_cell = fates[pair] or "open"
        if fates[pair] is not None and None not in (own.get(i), own.get(s)) and own[i] != own[s]:
            fates_cell += ", as its " + ("start" if fates[pair] == own[i] else "run")
        rows.append([name, whose(i), whose(s), f"{steps(last)} of {FATE_BY // 1000}k",
                     *[steps(first) if first is not None else "none" for first, _, _ in firsts],
                     " / ".join(rate(at) for _, _, at in firsts), fates_cell])
    header = [HEADER.strip("| "), "start: its own run", "run: its own run", "learning steps reached",
              *[f"first success, `{p}`" for p in fig3_files.PROTOCOLS], f"at {FATE_BY // 1000}k, `hrl2e` / `authors-replan`", "fate"]
    (out / "crossing.md").write_text(fig3_tables.markdown_table(header, rows))
    verdict = reading(fates, own)
    print(f"wrote {out}/crossing.csv and crossing.md; the grid: {verdict}")
    return verdict


def plot(found: dict, own_curves: dict, warmup: int, out: Path):
    """``crossing.png`` / ``.svg`` (the module's docstring). Returns the figure."""
    fig, (axes,) = fig3_plots.new_figure(len(fig3_files.PROTOCOLS))
    seeds = sorted({seed for pair in DESIGN for seed in pair})
    for ax, protocol in zip(axes, fig3_files.PROTOCOLS):
        for seed in seeds:
            if protocol in own_curves.get(seed, {}):
                steps, rates = own_curves[seed][protocol]
                keep = steps >= warmup
                ax.plot(steps[keep] - warmup, rates[keep], linestyle=STYLES[seed % len(STYLES)], color="0.6", lw=0.8,
                        label=f"own start and run, seed {seed}")
        for (i, s), per_protocol in sorted(found.items()):
            if protocol in per_protocol:
                steps, rates = per_protocol[protocol]
                keep = steps >= warmup
                ax.plot(steps[keep] - warmup, rates[keep], linestyle=STYLES[s % len(STYLES)], color=COLOURS.get(i, "k"), lw=1.8,
                        label=f"start of seed {i}, run seed {s}")
        ax.axvline(FATE_BY, color="k", lw=0.6, ls=":", label=f"{FATE_BY // 1000}k: the crossing runs' end")
    fig3_plots.success_axes(fig, axes, envs.resolve_env_id("AntMazeHRL2E"), "HRL2E, the start (init_seed) against the run (seed),")
    fig3_plots.save_figure(fig, out, "crossing")
    return fig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-f", "--folders", type=Path, nargs="+", default=[], help="zoo log folders of crossing runs to collect")
    parser.add_argument("--out", type=Path, default=Path("docs/results/fig3"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for folder in args.folders:
        collect(folder, args.out)
    env_id = envs.resolve_env_id("AntMazeHRL2E")
    warmup = int(register.entry_for(register.load_config(register.config_path(ALGO)), env_id)["learning_starts"])
    own_curves = {seed: per_protocol for (algo, seed), per_protocol in fig3_files.curves(args.out).items() if algo == ALGO}
    own = {seed: fate(per_protocol, warmup) for seed, per_protocol in own_curves.items()}
    found = crossing_curves(args.out)
    write_tables(found, own, warmup, args.out)
    plot(found, own_curves, warmup, args.out)
    fig3_tables.refresh_pages(args.out, {"crossing.md": HEADER})


if __name__ == "__main__":
    main()
