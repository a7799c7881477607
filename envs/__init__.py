"""Ant maze tasks for gymnasium; importing this package registers them (so rl-zoo's
``--gym-packages envs`` works):

- ``hrl2e/AntMaze-v0``: HIRO's U-shaped AntMaze, the literature's task (HIRO, HAC, HRAC papers);
- ``hrl2e/AntMazeHRL2E-v0``: the HRL2E authors' AntMaze, on which the HRL2E paper's Fig. 3(a) was
  measured (one inner wall cell instead of HIRO's U wall);
- ``hrl2e/AntPush-v0``: HIRO's AntPush (the authors used HIRO's layout);
- ``hrl2e/AntFall-v0``: HIRO's AntFall, on a platform with a chasm to bridge with a block; its goal
  space is (x, y, z);
- ``hrl2e/AntCorridor-v0``: a diagnostic task (not a paper task): the authors' maze with the
  target (16, 0) straight ahead along the open corridor, 500-step episodes.

Default episode lengths are the HRL2E paper's training horizons (Sec. V-A): 1500 for the mazes,
1000 for AntPush and (the authors' ``train_param_hiro.csv`` row 2) AntFall; HIRO's evaluation
protocol uses ``gymnasium.make(env_id, max_episode_steps=500, terminate_on_success=False)`` (see
:mod:`sb3_hrl2e.common.evaluation`).

What differs from the authors' compiled model is listed in :mod:`envs.model`.
"""

from __future__ import annotations

import gymnasium

from envs.ant_maze import AntCorridorEnv, AntFallEnv, AntMazeEnv, AntMazeHRL2EEnv, AntPushEnv

ENV_IDS = {
    "AntMaze": "hrl2e/AntMaze-v0",
    "AntMazeHRL2E": "hrl2e/AntMazeHRL2E-v0",
    "AntPush": "hrl2e/AntPush-v0",
    "AntFall": "hrl2e/AntFall-v0",
    "AntCorridor": "hrl2e/AntCorridor-v0",
}

_MAX_EPISODE_STEPS = {"AntMaze": 1500, "AntMazeHRL2E": 1500, "AntPush": 1000, "AntFall": 1000, "AntCorridor": 500}
_ENTRY_POINTS = {
    "AntMaze": "envs.ant_maze:AntMazeEnv",
    "AntMazeHRL2E": "envs.ant_maze:AntMazeHRL2EEnv",
    "AntPush": "envs.ant_maze:AntPushEnv",
    "AntFall": "envs.ant_maze:AntFallEnv",
    "AntCorridor": "envs.ant_maze:AntCorridorEnv",
}

for _name, _env_id in ENV_IDS.items():
    if _env_id not in gymnasium.registry:
        gymnasium.register(
            id=_env_id,
            entry_point=_ENTRY_POINTS[_name],
            max_episode_steps=_MAX_EPISODE_STEPS[_name],
        )


def resolve_env_id(name: str) -> str:
    """Map a short name to a full gymnasium id.

    ``"AntMaze"``, ``"AntMaze-v0"`` and ``"hrl2e/AntMaze-v0"`` (likewise AntPush) give the full
    id; any other registered gymnasium id (gymnasium-robotics ids included, registered here on
    demand) is returned unchanged.

    :raises ValueError: for an unknown name; the message lists the known short names.
    """
    for short, env_id in ENV_IDS.items():
        if name in (short, env_id.split("/", 1)[1], env_id):
            return env_id
    if name not in gymnasium.registry:
        import gymnasium_robotics

        gymnasium.register_envs(gymnasium_robotics)
    if name in gymnasium.registry:
        return name
    raise ValueError(
        f"Unknown environment {name!r}: expected one of {sorted(ENV_IDS)} "
        f"(or {sorted(ENV_IDS.values())}) or a registered gymnasium id."
    )


__all__ = ["ENV_IDS", "AntCorridorEnv", "AntFallEnv", "AntMazeEnv", "AntMazeHRL2EEnv", "AntPushEnv", "resolve_env_id"]
