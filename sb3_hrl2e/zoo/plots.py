"""The HRL2E paper's Fig. 3 from rl-zoo logs: success rate vs environment steps, one line per algorithm.

Each run (one seed) of :func:`sb3_hrl2e.zoo.runs.success_curves` becomes a curve of the per-evaluation
success rate; runs are cut to the shortest one and drawn as their mean with a band: +-1 std, or
with ``ci`` the 95 % bootstrap confidence interval of the mean at each evaluation
(:func:`sb3_hrl2e.zoo.metrics.mean_band`). ``protocol`` picks which evaluations are drawn and
``after_warmup`` the x-axis, as :mod:`sb3_hrl2e.zoo.runs` reads them.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from sb3_hrl2e.zoo.runs import X_AXIS, load_success_curves
from sb3_hrl2e.zoo.metrics import mean_band

#: what the band around a mean shows, by ``ci``
BAND = {False: "mean +- 1 std", True: "mean, 95% bootstrap CI"}


def format_steps(steps: float, position: Optional[int] = None) -> str:
    """A step count as an axis reads it: ``950``, ``100k``, ``12.5k``, ``1.5M`` (the function of a
    matplotlib ``FuncFormatter``, which passes the tick's ``position`` too)."""
    for scale, suffix in ((1e6, "M"), (1e3, "k")):
        if abs(steps) >= scale:
            return f"{steps / scale:g}{suffix}"
    return f"{steps + 0.0:g}"  # + 0.0: no "-0"


def step_axis(axis: Any) -> None:
    """Label a matplotlib axis of steps with :func:`format_steps` and let matplotlib choose how many
    ticks fit its length (``MaxNLocator(nbins="auto")``), so that labels such as ``100000`` and
    ``120000`` do not run together."""
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    axis.set_major_locator(MaxNLocator(nbins="auto", steps=[1, 2, 2.5, 5, 10]))
    axis.set_major_formatter(FuncFormatter(format_steps))


def draw_mean(ax: Any, x: np.ndarray, curves: np.ndarray, label: str, ci: bool = False,
              limits: Optional[tuple[float, float]] = None, **line: Any) -> Any:
    """Draw the mean of ``curves`` (n_runs, E) against ``x`` (E,) on ``ax`` with a band: +-1 std,
    or with ``ci`` the 95 % bootstrap interval of the mean (:func:`~sb3_hrl2e.zoo.metrics.mean_band`),
    clipped to ``limits``; ``line``: matplotlib arguments of the mean's line. Returns the line."""
    if ci:
        mean, low, high = mean_band(curves)
    else:
        mean, std = curves.mean(axis=0), curves.std(axis=0)
        low, high = mean - std, mean + std
    if limits is not None:
        low, high = np.clip(low, *limits), np.clip(high, *limits)
    (drawn,) = ax.plot(x, mean, label=label, **line)
    ax.fill_between(x, low, high, color=drawn.get_color(), alpha=0.2, linewidth=0)
    return drawn


def plot_success(
    folder: str | os.PathLike,
    env_id: str,
    algos: Sequence[str],
    out: str | os.PathLike,
    title: Optional[str] = None,
    after_warmup: bool = False,
    protocol: Optional[str] = None,
    ci: bool = False,
):
    """Draw Fig. 3 for ``env_id`` and write ``<out>.png`` and ``<out>.svg`` (``out`` without or with
    a ``.png``/``.svg`` suffix); ``after_warmup`` puts steps after the random warm-up on the x-axis
    (the paper's axis); ``protocol`` names the evaluations drawn (default: each run's
    ``evaluations.npz``); ``ci`` draws the 95 % bootstrap interval of the mean instead of +-1 std.
    Algorithms without logs are skipped with a message; at least one must have some. Returns the
    matplotlib ``Figure`` (one ``Line2D`` per algorithm on its axes, one band each in ``collections``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    drawn = []
    for algo in algos:
        try:
            steps, rates = load_success_curves(folder, algo, env_id, after_warmup, protocol)
        except FileNotFoundError as error:
            print(f"skipping {algo}: {error}")
            continue
        draw_mean(ax, steps, rates, f"{algo.upper()} ({len(rates)} seed{'s' * (len(rates) > 1)})", ci, (0, 1))
        drawn.append(algo)
    if not drawn:
        plt.close(fig)
        raise FileNotFoundError(
            f"no evaluation logs for any of {list(algos)} on {env_id} under {folder}: the zoo writes "
            f"evaluations.npz only when training evaluates, e.g. `sb3-hrl2e train --algo {algos[0]} --env {env_id} "
            f"-f {folder} --eval-freq 5000 --eval-episodes 2` (an evaluation every 5000 steps)"
        )
    ax.set_xlabel(X_AXIS[after_warmup])
    step_axis(ax.xaxis)
    ax.set_ylabel("success rate" + (f" ({protocol!r} protocol)" if protocol else ""))
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title or env_id)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", title=BAND[ci], title_fontsize="small")
    fig.tight_layout()
    out = Path(out)
    stem = out.with_suffix("") if out.suffix in (".png", ".svg") else out
    stem.parent.mkdir(parents=True, exist_ok=True)
    for suffix in (".png", ".svg"):
        fig.savefig(stem.with_suffix(suffix), dpi=150)
        print(f"wrote {stem.with_suffix(suffix)}")
    return fig
