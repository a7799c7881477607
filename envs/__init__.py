"""HIRO ant tasks for gymnasium; importing this package registers ``hrl2e/AntMaze-v0`` and
``hrl2e/AntPush-v0`` (so rl-zoo's ``--gym-packages envs`` works).

Default episode lengths are the HRL2E paper's training horizons (REFERENCE.md): AntMaze 1500,
AntPush 1000; override with ``gymnasium.make(env_id, max_episode_steps=500)`` for HIRO's
evaluation protocol (together with ``terminate_on_success=False``).
"""

from __future__ import annotations

import gymnasium

from envs.ant_maze import AntMazeEnv, AntPushEnv

ENV_IDS = {"AntMaze": "hrl2e/AntMaze-v0", "AntPush": "hrl2e/AntPush-v0"}

_MAX_EPISODE_STEPS = {"AntMaze": 1500, "AntPush": 1000}
_ENTRY_POINTS = {"AntMaze": "envs.ant_maze:AntMazeEnv", "AntPush": "envs.ant_maze:AntPushEnv"}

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


__all__ = ["ENV_IDS", "AntMazeEnv", "AntPushEnv", "resolve_env_id"]
