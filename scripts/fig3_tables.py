"""The tables of the Fig. 3 pages (``scripts/fig3_results.py``) at the paper's points: every run
(:func:`comparison`, :func:`table`), the statistics over seeds (:func:`statistics_table`), first
successes (:func:`first_success_table`) and the block (:func:`block_table`), and their copies in the
pages (:func:`refresh_pages`)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Optional

import numpy as np
from fig3_files import PROTOCOLS, ROWS, Paper, csv_cell, curves, is_earlier, over_seeds

from sb3_hrl2e.zoo.metrics import (
    first_success,
    improvement_estimate,
    iqm_estimate,
    mean_estimate,
)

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
    block_moved_share,block_distance,block_aside_share`` at every evaluation after the warm-up;
    the last empty where the evaluation did not record which way the block went) and ``block.md``:
    per run and protocol its first push (the first evaluation after the warm-up in which the block
    left its cell in an episode), and at each of the ``paper``'s points and at its last evaluation
    the share of episodes whose block left its cell, with the block's mean distance from its start
    in brackets and, where recorded, the share it went aside in (``, aside 0.10``; "not reached"
    past its last evaluation, "-" where the protocol was not evaluated). Returns whether any run had
    a block (no files are written otherwise)."""
    moved, distance = curves(out, "block_moved_share"), curves(out, "block_distance")
    aside = curves(out, "block_aside_share")
    if not moved:
        return False

    def cell(share: float, d: float, went_aside: Optional[float]) -> str:
        return f"{share:.2f} ({d:.1f})" + ("" if went_aside is None else f", aside {went_aside:.2f}")

    points = sorted({x for curve in paper.points.values() for x in curve})
    rows, lines = [], []
    for (algo, seed), per_protocol in sorted(moved.items(), key=lambda item: (list(ROWS).index(item[0][0]), item[0][1])):
        for protocol, (steps, shares) in sorted(per_protocol.items(), key=lambda item: PROTOCOLS.index(item[0])):
            keep = steps >= warmup
            x, shares, far = steps[keep] - warmup, shares[keep], distance[(algo, seed)][protocol][1][keep]
            aside_steps, aside_shares = aside.get((algo, seed), {}).get(protocol, (np.zeros(0), np.zeros(0)))
            aside_at = dict(zip(aside_steps.tolist(), aside_shares.tolist()))
            went = [aside_at.get(int(step)) for step in steps[keep]]
            rows += [[algo, seed, protocol, int(step), share, d, "" if a is None else a]
                     for step, share, d, a in zip(x, shares, far, went)]
            if not x.size:
                continue
            at = {int(step): cell(share, d, a) for step, share, d, a in zip(x, shares, far, went)}
            pushed = first_success(x, shares)
            lines.append([ROWS[algo][0], str(seed), f"`{protocol}`", "never" if pushed is None else f"{pushed // 1000}k",
                          *[at.get(point, "not reached" if point > x[-1] else "-") for point in points],
                          f"{at[int(x[-1])]} at {x[-1] // 1000}k"])
    with open(out / "block.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["algo", "seed", "protocol", "steps_after_warmup", "block_moved_share", "block_distance",
                         "block_aside_share"])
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
