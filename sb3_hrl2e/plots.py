"""The HRL2E paper's Fig. 3 from rl-zoo logs: success rate vs environment steps, one line per algorithm.

The zoo's EvalCallback writes ``<folder>/<algo>/<env name>_<run>/evaluations.npz`` with
``timesteps`` (E,) and ``successes`` (E, episodes) when the env reports ``info["is_success"]``.
Each run (one seed) becomes a curve of the per-evaluation success rate; runs are cut to the
shortest one and drawn as their mean with a +-1 std band.
"""

from __future__ import annotations

import glob
import os
from pathlib import Path
from typing import Optional, Sequence

import numpy as np


def env_folder_name(env_id: str) -> str:
    """The zoo's folder name of an env id (``hrl2e/AntMaze-v0`` -> ``hrl2e-AntMaze-v0``)."""
    return env_id.replace("/", "-")


def load_success_curves(folder: str | os.PathLike, algo: str, env_id: str) -> tuple[np.ndarray, np.ndarray]:
    """``(timesteps (E,), success rates (n_runs, E))`` of every run of ``algo`` on ``env_id``.

    :raises FileNotFoundError: when no run has an ``evaluations.npz``
    :raises ValueError: when a run's log has no ``successes`` (the env reported no ``is_success``)
    """
    pattern = os.path.join(os.fspath(folder), algo, f"{glob.escape(env_folder_name(env_id))}_*", "evaluations.npz")
    paths = sorted(glob.glob(pattern))
    if not paths:
        raise FileNotFoundError(f"no evaluations.npz for {algo} on {env_id}: nothing matches {pattern}")
    curves = []
    for path in paths:
        with np.load(path) as data:
            if "successes" not in data or data["successes"].size == 0:
                raise ValueError(f"{path} has no 'successes': the env must report info['is_success']")
            curves.append((data["timesteps"], data["successes"].astype(float).mean(axis=1)))
    length = min(len(t) for t, _ in curves)
    return curves[0][0][:length], np.stack([s[:length] for _, s in curves])


def plot_success(
    folder: str | os.PathLike,
    env_id: str,
    algos: Sequence[str],
    out: str | os.PathLike,
    title: Optional[str] = None,
):
    """Draw Fig. 3 for ``env_id`` and write ``<out>.png`` and ``<out>.svg`` (``out`` without or with
    a ``.png``/``.svg`` suffix). Algorithms without logs are skipped with a message; at least one
    must have some. Returns the matplotlib ``Figure`` (one ``Line2D`` per algorithm on its axes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    drawn = []
    for algo in algos:
        try:
            steps, rates = load_success_curves(folder, algo, env_id)
        except FileNotFoundError as error:
            print(f"skipping {algo}: {error}")
            continue
        mean, std = rates.mean(axis=0), rates.std(axis=0)
        (line,) = ax.plot(steps, mean, label=f"{algo.upper()} ({len(rates)} seed{'s' * (len(rates) > 1)})")
        ax.fill_between(steps, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), color=line.get_color(), alpha=0.2)
        drawn.append(algo)
    if not drawn:
        plt.close(fig)
        raise FileNotFoundError(
            f"no evaluation logs for any of {list(algos)} on {env_id} under {folder}: the zoo writes "
            f"evaluations.npz only when training evaluates, e.g. `sb3-hrl2e train --algo {algos[0]} --env {env_id} "
            f"-f {folder} --eval-freq 5000 --eval-episodes 2` (an evaluation every 5000 steps)"
        )
    ax.set_xlabel("environment steps")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title or env_id)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    fig.tight_layout()
    out = Path(out)
    stem = out.with_suffix("") if out.suffix in (".png", ".svg") else out
    stem.parent.mkdir(parents=True, exist_ok=True)
    for suffix in (".png", ".svg"):
        fig.savefig(stem.with_suffix(suffix), dpi=150)
        print(f"wrote {stem.with_suffix(suffix)}")
    return fig
