"""A sweep's grid: every (algorithm, env, seed) cell, the zoo arguments its trials share, and the
zoo run folder each cell trains in, all checked before Ray starts.

Cells of seed ``seeds[i]`` train in the zoo's run ``first_run_id + i``, for every algorithm and env
(``<folder>/<algo>/<env name>_<run id>``): ``first_run_id`` follows the latest run already in the
folders, so a sweep never writes into an earlier run, and a trial restarted by Tune, or continued by
``--resume``, finds its own run again (the run ids are part of each trial's config).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

GRID_KEYS = ("algo", "env", "seed")

# zoo options a sweep sets itself for each trial (with the sweep's option to use instead)
SWEEP_OWNED = {
    "--algo": "--algos",
    "--env": "--envs",
    "--seed": "--seeds",
    "-i": "--resume",
    "--trained-agent": "--resume",
    "-optimize": "sb3-hrl2e train -optimize",
    "--optimize-hyperparameters": "sb3-hrl2e train -optimize",
}


def _check_list(name: str, values: Sequence[Any]) -> None:
    if not values:
        raise ValueError(f"{name}: give at least one value")
    repeated = sorted({str(v) for v in values if list(values).count(v) > 1})
    if repeated:
        raise ValueError(f"{name}: {', '.join(repeated)} listed twice")


def make_config(algos: Sequence[str], envs: Sequence[str], seeds: Sequence[int], folder: str | os.PathLike,
                zoo_args: Sequence[str], checkpoint_freq: int) -> dict[str, Any]:
    """The trials' config, with the lists of algorithms, env ids and seeds under :data:`GRID_KEYS`
    (Tune's ``grid_search`` makes a trial of each combination; :func:`trial_argv` reads one). The
    zoo arguments are checked by the launcher, on each cell's :func:`trial_argv`, where the sweep
    starts (:func:`sb3_hrl2e.zoo.sweep.check_trials`), not here: the grid only describes the cells.

    Raises ``ValueError`` (naming the accepted values) for an unknown algorithm or env, an empty or
    repeated list, a non-positive ``checkpoint_freq`` or a zoo option the sweep sets itself.
    """
    import envs as our_envs
    from sb3_hrl2e.zoo import register

    _check_list("--algos", algos)
    for algo in algos:
        register.check_algo(algo)
    env_ids = [our_envs.resolve_env_id(env) for env in envs]
    _check_list("--envs", env_ids)
    _check_list("--seeds", seeds)
    if checkpoint_freq <= 0:
        raise ValueError(f"--checkpoint-freq must be a positive number of steps, got {checkpoint_freq}")
    for arg in zoo_args:
        flag = arg.split("=", 1)[0]
        if flag in SWEEP_OWNED:
            raise ValueError(f"{flag} is set by the sweep for each trial: use {SWEEP_OWNED[flag]}")
    folder = str(Path(folder).resolve())
    config = {
        "folder": folder,
        "zoo_args": list(zoo_args),
        "checkpoint_freq": checkpoint_freq,
        "seeds": list(seeds),
        "first_run_id": 1 + max(_latest_run_id(folder, algo, env_id) for algo in algos for env_id in env_ids),
    }
    return {**config, "algo": list(algos), "env": env_ids, "seed": list(seeds)}


def _latest_run_id(folder: str, algo: str, env_id: str) -> int:
    from rl_zoo3.utils import get_latest_run_id

    return get_latest_run_id(os.path.join(folder, algo), env_id.replace("/", "-"))


def run_id(config: dict[str, Any]) -> int:
    """The zoo run id of the cell in ``config``: one per seed, the same for every algorithm and env."""
    return config["first_run_id"] + config["seeds"].index(config["seed"])


def run_dir(config: dict[str, Any]) -> Path:
    """``<folder>/<algo>/<env name>_<run id>``: where the zoo writes the cell's run."""
    return Path(config["folder"], config["algo"], f"{config['env'].replace('/', '-')}_{run_id(config)}")


def trial_argv(config: dict[str, Any]) -> list[str]:
    """``sb3_hrl2e.zoo.train`` arguments of the cell in ``config`` (the zoo options given to the sweep last)."""
    return ["--algo", config["algo"], "--env", config["env"], "--seed", str(config["seed"]), "-f", config["folder"],
            *config["zoo_args"]]


def trial_name(trial: Any) -> str:
    """A Tune trial's name and folder: ``<algo>_<env name>_seed<seed>``."""
    config = trial.config
    return f"{config['algo']}_{config['env'].replace('/', '-')}_seed{config['seed']}"
