"""An MP4 or GIF of one episode of a trained agent, with the target (green) and the current
subgoal (red) drawn as spheres in the MuJoCo scene (needs a GL backend: ``MUJOCO_GL=egl`` headless).

A point with a z coordinate (AntFall's 3-D target and subgoals, goal space (x, y, z)) is drawn
where it is; a planar one (x, y) is drawn resting on the floor."""

from __future__ import annotations

import os
from typing import Any

import numpy as np


def _target(env: Any) -> np.ndarray | None:
    """The task's target position, (x, y) or (x, y, z): HIRO tasks' ``target``, gymnasium-robotics
    mazes' ``goal``."""
    base = env.unwrapped
    for name in ("target", "goal"):
        value = getattr(base, name, None)
        if value is not None:
            return np.asarray(value, dtype=float)
    return None


def marker_position(point: np.ndarray, radius: float) -> np.ndarray:
    """Where a sphere of ``radius`` marks ``point`` (shape (G,), G >= 2): at its (x, y, z) when it has a
    z, else at (x, y) resting on the floor (z = ``radius``); shape (3,)."""
    point = np.asarray(point, dtype=float)
    return point[:3].copy() if point.size >= 3 else np.array([point[0], point[1], radius])


def count_frames(path: str | os.PathLike) -> int:
    """The frames ``path`` holds, read back one at a time (a GIF writer merges identical
    consecutive frames, so this can be fewer than were rendered)."""
    import imageio.v3 as iio

    return sum(1 for _ in iio.imiter(path))


def record_episode(model: Any, env: Any, out: str | os.PathLike, n_steps: int = 500, seed: int = 0, fps: int = 30,
                   deterministic: bool = True) -> int:
    """Play up to ``n_steps`` steps of ``model`` on ``env`` (a ``GoalConditionedAntWrapper`` made with
    ``render_mode="rgb_array"``) with a progress bar, draw the markers and write the frames to
    ``out`` (``.mp4`` or ``.gif``, by suffix). Returns the number of frames rendered."""
    import imageio
    import mujoco
    from tqdm import tqdm

    from sb3_hrl2e.trajectories import absolute_subgoal

    viewer = env.unwrapped.mujoco_renderer._get_viewer("rgb_array")
    radius = 0.08 * float(env.goal_space.high[0])  # 0.8 on the HIRO tasks (x range +-10)
    target = _target(env)
    obs, _ = env.reset(seed=seed)
    state, start, frames = None, np.ones(1, dtype=bool), []
    with tqdm(total=n_steps, desc=f"recording {os.fspath(out)}", unit="frame") as progress:
        for _ in range(n_steps):
            action, state = model.predict(obs[None], state=state, episode_start=start, deterministic=deterministic)
            start = np.zeros(1, dtype=bool)
            if target is not None:
                viewer.add_marker(pos=marker_position(target, radius), size=np.full(3, 1.25 * radius),
                                  rgba=np.array([0.1, 0.8, 0.1, 0.6]), type=mujoco.mjtGeom.mjGEOM_SPHERE)
            if state is not None:  # f(s_t) + g_t (HRL2E, HIRO) or HAC's subgoal: where the low level is sent
                viewer.add_marker(pos=marker_position(absolute_subgoal(state), radius), size=np.full(3, radius),
                                  rgba=np.array([0.9, 0.1, 0.1, 0.8]), type=mujoco.mjtGeom.mjGEOM_SPHERE)
            frames.append(env.render())
            progress.update()
            obs, _, terminated, truncated, _ = env.step(action[0])
            if terminated or truncated:
                break
    out = os.fspath(out)
    if out.endswith(".gif"):
        imageio.mimsave(out, frames, duration=1000 / fps, loop=0)
    else:
        imageio.mimsave(out, frames, fps=fps, macro_block_size=1)
    return len(frames)
