"""What the zoo's run folders recorded: evaluations (success rate against steps) and training
episodes, one run (seed) at a time, read as ``sb3-hrl2e plot`` and ``sb3-hrl2e compare`` read them.

The zoo writes one folder per run, ``<folder>/<algo>/<env name>_<run>/``, holding:

- ``evaluations.npz`` (the evaluation callback, :mod:`sb3_hrl2e.common.callbacks`): ``timesteps``
  (E,) and ``successes`` (E, episodes) when the env reports ``info["is_success"]``; the run's
  primary protocol. ``protocol`` names other evaluations, e.g. ``"authors-replan"`` from
  ``evaluations_authors-replan.npz`` (:func:`sb3_hrl2e.common.callbacks.evaluations_path`);
- ``0.monitor.csv`` (SB3's ``Monitor`` on the training env, which the zoo puts in the run folder):
  one row per training episode, its return ``r``, length ``l``, wall time ``t`` and ``is_success``;
- ``<env name>/args.yml`` and ``<env name>/config.yml``: the zoo's arguments (``seed``,
  ``trained_agent`` of a run continued with ``-i``) and hyperparameters (``learning_starts``).
- ``<env name>/machine.yml`` (:mod:`sb3_hrl2e.common.machine`): the CPU, kernel settings and
  versions the run computed with.

A run continued with ``-i`` (a new run folder) is joined to the run it continues.

Two x-axes for evaluations: environment steps since the start (``after_warmup=False``), or, as the
HRL2E paper's Fig. 3 (its authors log at ``t - start_timestep``), steps after the run's random
warm-up (``learning_starts``), evaluations before it left out.
"""

from __future__ import annotations

import csv
import glob
import os
import re
import sys
from pathlib import Path
from typing import Any, NamedTuple, Optional

import numpy as np

from sb3_hrl2e.common.machine import MACHINE_FILE

#: the x-axis of evaluations, by ``after_warmup``
X_AXIS = {False: "environment steps", True: "steps after the random warm-up (learning_starts)"}
#: the zoo options recorded in a run's ``args.yml`` that :func:`resume_point` matches besides the seed
RUN_OPTIONS = ("hyperparams", "env_kwargs")
#: what :func:`evaluation_history` reads from an evaluations ``.npz`` (each where the file has it)
HISTORY_KEYS = ("timesteps", "successes", "results", "closest_distances", "block_distances", "block_moved",
                "block_displacements")
#: what a continued run may record and the run it continues not (written by a later version): NaN there
FILLED_KEYS = ("block_displacements",)
#: the training env's SB3 ``Monitor`` file in a zoo run folder (one env: our algorithms train on one)
MONITOR_FILE = "0.monitor.csv"


def env_folder_name(env_id: str) -> str:
    """The zoo's folder name of an env id (``hrl2e/AntMaze-v0`` -> ``hrl2e-AntMaze-v0``)."""
    return env_id.replace("/", "-")


def _zoo_yaml(run: str | os.PathLike, name: str) -> dict[str, Any]:
    """``<run>/<env name>/<name>`` (the zoo's ``config.yml`` or ``args.yml``) as a dict.

    :raises FileNotFoundError: when the run has no such file
    """
    from sb3_hrl2e.zoo.register import read_run_file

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


def seed_of(run: str | os.PathLike) -> Optional[int]:
    """The ``--seed`` of a zoo run, from its ``<env name>/args.yml``; None when it has none."""
    try:
        seed = _zoo_yaml(run, "args.yml").get("seed")
    except FileNotFoundError:
        return None
    return None if seed is None else int(seed)


def init_seed_of(run: str | os.PathLike) -> Optional[int]:
    """The seed of a zoo run's initial networks: its ``init_seed`` hyperparameter (``-params
    init_seed:I``, in ``<env name>/config.yml``), else its ``--seed``; None when it records neither."""
    try:
        init_seed = _zoo_yaml(run, "config.yml").get("init_seed")
    except FileNotFoundError:
        init_seed = None
    return seed_of(run) if init_seed is None else int(init_seed)


def _trained_agent(run: str | os.PathLike) -> Optional[Path]:
    """The agent ``run`` was continued from (the zoo's ``-i``, ``trained_agent`` in its ``args.yml``)."""
    try:
        agent = _zoo_yaml(run, "args.yml").get("trained_agent")
    except FileNotFoundError:
        return None
    return Path(agent) if agent else None


def continued_from(run: str | os.PathLike) -> Optional[Path]:
    """The run folder whose checkpoint ``run`` continues (the zoo's ``-i``, recorded as
    ``trained_agent`` in its ``args.yml``), if that folder has evaluations; else None."""
    agent = _trained_agent(run)
    return agent.parent if agent is not None and (agent.parent / "evaluations.npz").is_file() else None


def machines(run: str | os.PathLike) -> list[dict[str, Any]]:
    """Where a run computed, with the runs it continues (``-i``), first run first: per run folder
    ``run`` (its name), ``from_step`` (0, or the step of the checkpoint it continued) and ``machine``
    (its ``<env name>/machine.yml``, :func:`sb3_hrl2e.common.machine.machine_info`; None for a run
    made before runs recorded it)."""
    chain, folder = [], Path(run)
    while folder is not None:
        agent = _trained_agent(folder)
        try:
            machine = _zoo_yaml(folder, MACHINE_FILE)
        except FileNotFoundError:
            machine = None
        chain.append({"run": folder.name, "from_step": 0 if agent is None else _resumed_at(agent), "machine": machine})
        folder = continued_from(folder)
    return chain[::-1]


def evaluation_history(run: str | os.PathLike, protocol: Optional[str] = None) -> dict[str, np.ndarray]:
    """``timesteps`` (E,), ``successes`` (E, episodes) and ``results`` (E, episodes) of a run, and
    ``closest_distances``, ``block_distances`` and ``block_moved`` (E, episodes; the last two on a
    task with a movable block) where every log of it has them, together with the runs it
    continues: the earlier run's evaluations before the first of this one, then this one's (a
    killed run's evaluations after its checkpoint are superseded). ``block_displacements`` (E,
    episodes, 2) is kept where the last log has it, NaN for the evaluations of an earlier log
    written before it was recorded (:data:`FILLED_KEYS`).

    :raises ValueError: when a log has no ``successes`` (the env reported no ``is_success``)
    :raises FileNotFoundError: when the run has no evaluations under ``protocol``
    """
    from sb3_hrl2e.common.callbacks import evaluations_path

    path = evaluations_path(run, protocol)
    with np.load(path) as data:
        if "successes" not in data or data["successes"].size == 0:
            raise ValueError(f"{path} has no 'successes': the env must report info['is_success']")
        history = {key: data[key] for key in HISTORY_KEYS if key in data}
    parent = continued_from(run)
    if parent is None:
        return history
    earlier = evaluation_history(parent, protocol)
    keep = earlier["timesteps"] < history["timesteps"][0]
    for key in FILLED_KEYS:
        if key in history and key not in earlier:
            earlier[key] = np.full((len(keep), *history[key].shape[1:]), np.nan)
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


def options_of(run: str | os.PathLike) -> dict[str, dict[str, Any]]:
    """The options of a zoo run that make it another experiment than a run of the same seed:
    ``hyperparams`` (``-params``) and ``env_kwargs`` (``--env-kwargs``) as its ``<env name>/args.yml``
    records them, ``{}`` for one not given (or no ``args.yml``)."""
    try:
        recorded = _zoo_yaml(run, "args.yml")
    except FileNotFoundError:
        recorded = {}
    return {name: dict(recorded.get(name) or {}) for name in RUN_OPTIONS}


def resume_point(
    folder: str | os.PathLike, algo: str, env_id: str, seed: int, options: Optional[dict[str, dict[str, Any]]] = None
) -> Optional[tuple[Path, int]]:
    """Where ``sb3-hrl2e train --resume`` continues a run of ``algo`` on ``env_id`` with ``--seed
    seed`` under ``folder``: the agent ``.zip`` of the latest step, and that step, among the
    checkpoints and final models (not ``best_model.zip``) of that seed's run folders whose
    ``replay_buffer.npz`` holds that agent's buffers. An agent without its buffers (an older
    checkpoint, since each checkpoint overwrites the file; a run without ``--save-replay-buffer``)
    is never chosen: continued on empty buffers, it would be another experiment. Given ``options``
    (:func:`options_of`'s form), a run folder trained with other ones is not that run either, and a
    line on stderr names it. None: no such agent.
    """
    from sb3_hrl2e.common.io import REPLAY_BUFFER_FILE
    from sb3_hrl2e.common.resume import check_buffers_match
    from sb3_hrl2e.common.safe_load import saved_step

    found = []
    for run in sorted(Path(folder, algo).glob(f"{glob.escape(env_folder_name(env_id))}_*")):
        if not (run / REPLAY_BUFFER_FILE).is_file() or seed_of(run) != seed:
            continue
        if options is not None and (recorded := options_of(run)) != options:
            print(f"--resume: {run} has seed {seed} but was trained with {recorded}, not {options}: another run, "
                  "not continued", file=sys.stderr)
            continue
        for agent in run.glob("*.zip"):
            if agent.name == "best_model.zip":
                continue
            try:
                check_buffers_match(agent)
                found.append((saved_step(agent), agent))
            except ValueError:  # another step's buffers, or not a readable agent (a save cut off)
                continue
    if not found:
        return None
    step, agent = max(found)
    return agent, step


class SuccessCurve(NamedTuple):
    """One run's success rate at each of its evaluations: ``steps`` (E,) on the x-axis asked for,
    ``rates`` (E,); ``run`` is its (last) run folder, ``seed`` its ``--seed`` (None: no ``args.yml``)."""

    run: Path
    seed: Optional[int]
    steps: np.ndarray
    rates: np.ndarray


def success_curves(
    folder: str | os.PathLike, algo: str, env_id: str, after_warmup: bool = False, protocol: Optional[str] = None
) -> list[SuccessCurve]:
    """The success curve of every run of ``algo`` on ``env_id`` that no other run continues (see
    :func:`evaluation_history`), each on its own evaluations; with ``after_warmup`` the steps count
    from each run's ``learning_starts`` (earlier evaluations dropped).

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
        curves.append(SuccessCurve(run, seed_of(run), steps, rates))
    return curves


def load_success_curves(
    folder: str | os.PathLike, algo: str, env_id: str, after_warmup: bool = False, protocol: Optional[str] = None
) -> tuple[np.ndarray, np.ndarray]:
    """``(timesteps (E,), success rates (n_runs, E))`` of every run of ``algo`` on ``env_id``
    (:func:`success_curves`), cut to the shortest run.

    :raises FileNotFoundError: when no run has an ``evaluations.npz``
    :raises ValueError: when a run's log has no ``successes`` (the env reported no ``is_success``)
    """
    curves = success_curves(folder, algo, env_id, after_warmup, protocol)
    length = min(len(curve.steps) for curve in curves)
    return curves[0].steps[:length], np.stack([curve.rates[:length] for curve in curves])


def describe_steps(steps: np.ndarray) -> str:
    """Steps for a message: ``"10000 to 450000 every 10000"`` when evenly spaced, else the list."""
    steps = [int(s) for s in steps]
    gaps = set(np.diff(steps).tolist())
    if len(steps) > 3 and len(gaps) == 1:
        return f"{steps[0]} to {steps[-1]} every {gaps.pop()}"
    return str(steps) if steps else "none"


def rates_at(curves: list[SuccessCurve], step: int, axis: str = "environment steps") -> np.ndarray:
    """The success rate of each run at its evaluation at exactly ``step``: (n_runs,).

    :param axis: what ``step`` counts, for the message
    :raises ValueError: naming the run and the steps it has, where a run has no evaluation at ``step``
        (stopped before it, or evaluated on another grid)
    """
    rates = []
    for curve in curves:
        at = np.flatnonzero(curve.steps == step)
        if at.size == 0:
            raise ValueError(f"{curve.run} has no evaluation at step {step} ({axis}); it has evaluations at "
                             f"{describe_steps(curve.steps)}")
        rates.append(curve.rates[at[0]])
    return np.array(rates)


class TrainingEpisodes(NamedTuple):
    """A run's training episodes in order, from its SB3 ``Monitor`` file(s): ``returns`` (N,),
    ``lengths`` (N,), ``end_steps`` (N,) the environment step at which each ended, and
    ``successes`` (N,) its ``is_success`` (NaN where the monitor did not record it)."""

    returns: np.ndarray
    lengths: np.ndarray
    end_steps: np.ndarray
    successes: np.ndarray


def _read_monitor(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(returns, lengths, successes) of an SB3 ``Monitor`` CSV (a ``#{json}`` line, then ``r,l,t,...``)."""
    with open(path, newline="") as f:
        first = f.readline()
        if not first.startswith("#"):
            raise ValueError(f"{path} is not an SB3 Monitor file: its first line is not the '#{{...}}' header")
        rows = list(csv.DictReader(f))
    flag = {"True": 1.0, "False": 0.0}
    returns = np.array([float(row["r"]) for row in rows])
    lengths = np.array([int(row["l"]) for row in rows])
    successes = np.array([flag.get(row.get("is_success") or "", np.nan) for row in rows])
    return returns, lengths, successes


def _resumed_at(agent: Path) -> int:
    """The step count of the agent a run was continued from: ``rl_model_<n>_steps.zip`` names it, any
    other agent file records it (``num_timesteps`` in its JSON data, read without unpickling).

    :raises FileNotFoundError: neither the name nor the file tells
    """
    from sb3_hrl2e.common.safe_load import saved_step

    match = re.fullmatch(r"rl_model_(\d+)_steps\.zip", agent.name)
    if match:
        return int(match.group(1))
    if not agent.is_file():
        raise FileNotFoundError(f"cannot tell at which step a run continued from {agent}: the file is gone and "
                                "its name is not rl_model_<steps>_steps.zip")
    return saved_step(agent)


def training_episodes(run: str | os.PathLike) -> TrainingEpisodes:
    """The training episodes of a run, together with the runs it continues (``-i``): the earlier
    run's episodes that ended by the step it was continued from, then this run's (whose step count
    goes on from there; the episode under way at the checkpoint is lost, as the continued run starts
    a new one).

    :raises FileNotFoundError: when the run (or one it continues) has no ``0.monitor.csv``
    :raises ValueError: when that file is not an SB3 ``Monitor`` file
    """
    path = Path(run) / MONITOR_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{run} has no {MONITOR_FILE} (SB3's Monitor of the training env, written by "
                                "`sb3-hrl2e train` in every run folder)")
    returns, lengths, successes = _read_monitor(path)
    agent = _trained_agent(run)
    if agent is None:
        return TrainingEpisodes(returns, lengths, np.cumsum(lengths), successes)
    start = _resumed_at(agent)
    earlier = training_episodes(agent.parent)
    keep = earlier.end_steps <= start
    return TrainingEpisodes(
        np.concatenate([earlier.returns[keep], returns]), np.concatenate([earlier.lengths[keep], lengths]),
        np.concatenate([earlier.end_steps[keep], start + np.cumsum(lengths)]),
        np.concatenate([earlier.successes[keep], successes]),
    )
