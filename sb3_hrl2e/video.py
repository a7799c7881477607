"""An MP4 or GIF of one episode of a trained agent, with the target (green) and the current
subgoal (red) drawn as spheres in the MuJoCo scene (needs a GL backend: ``MUJOCO_GL=egl`` headless)."""

from __future__ import annotations

import os
from typing import Any

import numpy as np


def _target_xy(env: Any) -> np.ndarray | None:
    """The task's target position: HIRO tasks' ``target``, gymnasium-robotics mazes' ``goal``."""
    base = env.unwrapped
    for name in ("target", "goal"):
        value = getattr(base, name, None)
        if value is not None:
            return np.asarray(value, dtype=float)[:2]
    return None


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

    viewer = env.unwrapped.mujoco_renderer._get_viewer("rgb_array")
    radius = 0.08 * float(env.goal_space.high[0])  # 0.8 on the HIRO tasks (goal range +-10)
    target = _target_xy(env)
    obs, _ = env.reset(seed=seed)
    state, start, frames = None, np.ones(1, dtype=bool), []
    with tqdm(total=n_steps, desc=f"recording {os.fspath(out)}", unit="frame") as progress:
        for _ in range(n_steps):
            action, state = model.predict(obs[None], state=state, episode_start=start, deterministic=deterministic)
            start = np.zeros(1, dtype=bool)
            if target is not None:
                viewer.add_marker(pos=np.array([*target, radius]), size=np.full(3, 1.25 * radius),
                                  rgba=np.array([0.1, 0.8, 0.1, 0.6]), type=mujoco.mjtGeom.mjGEOM_SPHERE)
            if state is not None:  # subgoal = f(s_t) + g_t, the absolute point the low level is sent to
                subgoal = np.asarray(state.position[0]) + np.asarray(state.goal[0])
                viewer.add_marker(pos=np.array([*subgoal[:2], radius]), size=np.full(3, radius),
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
