"""The figures of the Fig. 3 pages (``scripts/fig3_results.py``): success against steps per seed
(:func:`plot_seeds`) and over seeds with its band (:func:`plot_means`), both beside the paper's
points, and the training episode return (:func:`plot_returns`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fig3_files import (
    AUTHORS_CODE,
    EARLIER,
    PROTOCOLS,
    ROWS,
    Paper,
    is_earlier,
    over_seeds,
)

COLOURS = {"hrl2e": "tab:red", "hiro": "tab:blue", "hac": "tab:purple", AUTHORS_CODE: "tab:green"}
# One dash pattern per seed of an algorithm (seeds 0-4: solid, dashed, dash-dot, dash-dot-dot, long
# dash; then again), so that five seeds in one colour stay apart; dotted is the earlier runs'.
SEED_STYLES = ("-", "--", "-.", (0, (3, 1, 1, 1, 1, 1)), (0, (8, 2)))
EARLIER_STYLE = ":"
#: a panel's legend with more entries than this goes below the panel (the per-seed figures)
LEGEND_INSIDE = 8
LEGEND_COLUMNS = 2
LEGEND_ROW_INCHES = 0.17


def label(algo: str, seed: int) -> str:
    if algo.removesuffix(EARLIER) == AUTHORS_CODE:
        return f"the authors' code, seed {seed}" + (" (earlier run, random start)" if is_earlier(algo) else "")
    return f"{algo.removesuffix(EARLIER).upper()} seed {seed}" + (" (earlier preset)" if is_earlier(algo) else "")


def colour(algo: str) -> str:
    return COLOURS.get(AUTHORS_CODE if algo.removesuffix(EARLIER) == AUTHORS_CODE else ROWS.get(algo, ("", algo))[1], "k")


def line_style(algo: str, seed: int):
    """The per-seed figure's line of ``seed`` of ``algo``: :data:`SEED_STYLES`, or dotted for an earlier run."""
    return EARLIER_STYLE if is_earlier(algo) else SEED_STYLES[seed % len(SEED_STYLES)]


def _seeds(seeds: list[int]) -> str:
    return f"seed{'s' * (len(seeds) > 1)} {', '.join(map(str, seeds))}"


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
    """The ``paper``'s points of ``algos``: those with a curve in this panel (HAC has no
    ``authors-replan`` protocol, so its points stay off that panel)."""
    for algo, points in paper.points.items():
        if algo in algos:
            ax.plot(list(points), list(points.values()), "o--", color=colour(algo), mfc="white",
                    label=f"paper, {algo.upper()} (mean of 5)")


def _legend(ax) -> int:
    """The panel's legend: in its upper left corner when it has at most :data:`LEGEND_INSIDE`
    entries, else below the panel in :data:`LEGEND_COLUMNS` columns of smaller type, off the curves
    and no wider than the panel. Returns the number of legend rows below the panel."""
    entries = len(ax.get_legend_handles_labels()[0])
    if entries <= LEGEND_INSIDE:
        if entries:  # none in a folder with no runs yet
            ax.legend(loc="upper left", fontsize=7)
        return 0
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=LEGEND_COLUMNS, fontsize=6)
    return -(-entries // LEGEND_COLUMNS)


def success_axes(fig, axes, env_id: str, title: str) -> None:
    rows_below = 0
    for ax, protocol in zip(axes, PROTOCOLS):
        ax.set_title(f"{protocol!r} protocol")
        ax.set_xlabel("steps after the random warm-up (the paper's x axis)")
        ax.grid(alpha=0.3)
        rows_below = max(rows_below, _legend(ax))
    fig.set_figheight(fig.get_figheight() + LEGEND_ROW_INCHES * rows_below)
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
                ax.plot(steps[keep] - warmup, rates[keep], linestyle=line_style(algo, seed), color=colour(algo),
                        alpha=0.8, label=label(algo, seed))
        _papers_points(ax, {ROWS[a][1] for (a, _), per_protocol in found.items() if a in ROWS and protocol in per_protocol},
                       paper)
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
        _papers_points(ax, {ROWS[algo][1] for algo, p in means if p == protocol}, paper)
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
