"""The HRL2E paper's Fig. 3 from rl-zoo logs: success rate vs environment steps, one line per algorithm.

The zoo's EvalCallback writes ``<folder>/<algo>/<env name>_<run>/evaluations.npz`` with
``timesteps`` (E,) and ``successes`` (E, episodes) when the env reports ``info["is_success"]``.
Each run (one seed) becomes a curve of the per-evaluation success rate; runs are cut to the
shortest one and drawn as their mean with a +-1 std band.

A run continued with ``-i`` (a new run folder) is joined to the run it continues.

``protocol`` picks which evaluations are drawn: by default the zoo's ``evaluations.npz`` (the
run's primary protocol), or a named one, e.g. ``"authors-replan"`` from
``evaluations_authors-replan.npz`` (:func:`sb3_hrl2e.common.callbacks.evaluations_path`).

Two x-axes: environment steps since the start (``after_warmup=False``), or, as the HRL2E paper's
Fig. 3 (its authors log at ``t - start_timestep``), steps after the run's random warm-up
(``learning_starts``, read from the run's ``config.yml``), evaluations before it left out.
"""

from __future__ import annotations

import glob
import os
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np


def env_folder_name(env_id: str) -> str:
    """The zoo's folder name of an env id (``hrl2e/AntMaze-v0`` -> ``hrl2e-AntMaze-v0``)."""
    return env_id.replace("/", "-")


def _zoo_yaml(run: str | os.PathLike, name: str) -> dict[str, Any]:
    """``<run>/<env name>/<name>`` (the zoo's ``config.yml`` or ``args.yml``) as a dict.

    :raises FileNotFoundError: when the run has no such file
    """
    from sb3_hrl2e.zoo import read_run_file

    paths = sorted(Path(run).glob(f"*/{name}"))
    if not paths:
        raise FileNotFoundError(f"{run} has no <env>/{name}")
    return read_run_file(paths[0])


def learning_starts_of(run: str | os.PathLike) -> int:
    """The ``learning_starts`` of a zoo run folder, from its ``<env name>/config.yml`` (the
    hyperparameters the zoo used); 0 when the config does not set it.

    :raises FileNotFoundError: when the run has no ``config.yml``
    """
    try:
        hyperparams = _zoo_yaml(run, "config.yml")
    except FileNotFoundError:
        raise FileNotFoundError(f"{run} has no <env>/config.yml to read learning_starts from") from None
    return int(hyperparams.get("learning_starts", 0))


def continued_from(run: str | os.PathLike) -> Optional[Path]:
    """The run folder whose checkpoint ``run`` continues (the zoo's ``-i``, recorded as
    ``trained_agent`` in its ``args.yml``), if that folder has evaluations; else None."""
    try:
        agent = _zoo_yaml(run, "args.yml").get("trained_agent")
    except FileNotFoundError:
        return None
    parent = Path(agent).parent if agent else None
    return parent if parent is not None and (parent / "evaluations.npz").is_file() else None


def evaluation_history(run: str | os.PathLike, protocol: Optional[str] = None) -> dict[str, np.ndarray]:
    """``timesteps`` (E,), ``successes`` (E, episodes) and ``results`` (E, episodes) of a run, and
    ``closest_distances`` (E, episodes) where every log of it has them, together with the runs it
    continues: the earlier run's evaluations before the first of this one, then this one's (a
    killed run's evaluations after its checkpoint are superseded).

    :raises ValueError: when a log has no ``successes`` (the env reported no ``is_success``)
    :raises FileNotFoundError: when the run has no evaluations under ``protocol``
    """
    from sb3_hrl2e.common.callbacks import evaluations_path

    path = evaluations_path(run, protocol)
    with np.load(path) as data:
        if "successes" not in data or data["successes"].size == 0:
            raise ValueError(f"{path} has no 'successes': the env must report info['is_success']")
        history = {key: data[key] for key in ("timesteps", "successes", "results", "closest_distances") if key in data}
    parent = continued_from(run)
    if parent is None:
        return history
    earlier = evaluation_history(parent, protocol)
    keep = earlier["timesteps"] < history["timesteps"][0]
    return {key: np.concatenate([earlier[key][keep], history[key]]) for key in history if key in earlier}


def final_runs(folder: str | os.PathLike, algo: str, env_id: str) -> list[Path]:
    """The run folders of ``algo`` on ``env_id`` under ``folder`` with an ``evaluations.npz`` that no
    other run continues: one per seed, each the end of its chain of ``-i`` continuations.

    :raises FileNotFoundError: when no run has an ``evaluations.npz``
    """
    pattern = os.path.join(os.fspath(folder), algo, f"{glob.escape(env_folder_name(env_id))}_*", "evaluations.npz")
    runs = [Path(p).parent for p in sorted(glob.glob(pattern))]
    if not runs:
        raise FileNotFoundError(f"no evaluations.npz for {algo} on {env_id}: nothing matches {pattern}")
    continued = {parent.resolve() for parent in map(continued_from, runs) if parent is not None}
    return [run for run in runs if run.resolve() not in continued]


def load_success_curves(
    folder: str | os.PathLike, algo: str, env_id: str, after_warmup: bool = False, protocol: Optional[str] = None
) -> tuple[np.ndarray, np.ndarray]:
    """``(timesteps (E,), success rates (n_runs, E))`` of every run of ``algo`` on ``env_id``: one
    curve per run that no other run continues (see :func:`evaluation_history`); with
    ``after_warmup`` the steps count from each run's ``learning_starts`` (earlier evaluations dropped).

    :raises FileNotFoundError: when no run has an ``evaluations.npz``
    :raises ValueError: when a run's log has no ``successes`` (the env reported no ``is_success``)
    """
    curves = []
    for run in final_runs(folder, algo, env_id):
        history = evaluation_history(run, protocol)
        steps, rates = history["timesteps"], history["successes"].astype(float).mean(axis=1)
        if after_warmup:
            start = learning_starts_of(run)
            steps, rates = steps[steps >= start] - start, rates[steps >= start]
        curves.append((steps, rates))
    length = min(len(t) for t, _ in curves)
    return curves[0][0][:length], np.stack([s[:length] for _, s in curves])


def plot_success(
    folder: str | os.PathLike,
    env_id: str,
    algos: Sequence[str],
    out: str | os.PathLike,
    title: Optional[str] = None,
    after_warmup: bool = False,
    protocol: Optional[str] = None,
):
    """Draw Fig. 3 for ``env_id`` and write ``<out>.png`` and ``<out>.svg`` (``out`` without or with
    a ``.png``/``.svg`` suffix); ``after_warmup`` puts steps after the random warm-up on the x-axis
    (the paper's axis); ``protocol`` names the evaluations drawn (default: each run's
    ``evaluations.npz``). Algorithms without logs are skipped with a message; at least one must have
    some. Returns the matplotlib ``Figure`` (one ``Line2D`` per algorithm on its axes)."""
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
    ax.set_xlabel("steps after the random warm-up (learning_starts)" if after_warmup else "environment steps")
    ax.set_ylabel("success rate" + (f" ({protocol!r} protocol)" if protocol else ""))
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
