"""An MP4 or GIF of one episode of a trained agent, with the target (green) and the current
subgoal (red) drawn as spheres in the MuJoCo scene (needs a GL backend: ``MUJOCO_GL=egl`` headless).

Two cameras (:data:`CAMERAS`): ``follow`` tracks the torso from above and behind, close enough that
the legs show; ``top`` is the task's own top-down view of the whole maze, in which the ant is a few
pixels wide. The block of AntPush and AntFall is part of the scene, a red box (the subgoal marker's
red): the top view always shows it, the follow view when it is near the ant (at the start of
AntPush, 4 ahead, along the top of the frame). A point with a z coordinate (AntFall's 3-D target
and subgoals, goal space (x, y, z)) is drawn where it is; a planar one (x, y) is drawn resting on
the floor."""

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


# The follow camera looks at the torso from FOLLOW_DISTANCE away, FOLLOW_ELEVATION degrees down: it
# stands 3.4 behind the torso and 7.3 above it, so in a corridor (walls 4 away from its middle, 4
# high) no wall comes between it and the ant, and a 480-pixel frame shows about 6.6 across at the
# torso, where the legs (span about 1.6) take a quarter of the width, and 5 ahead of the ant.
# "Behind" is fixed for the episode: the camera looks from the ant's start towards the target, the
# direction the ant sets off in; turning with the torso would spin the picture, since the ant walks
# in any direction whatever its heading.
FOLLOW_DISTANCE = 8.0
FOLLOW_ELEVATION = -65.0
CAMERAS = ("follow", "top")
# A marker's radius per unit of the goal space's x half-width (10 on the HIRO tasks: 0.3 close up,
# 0.8 over the whole maze), so that a subgoal next to the ant does not hide it in the follow view
MARKER_SCALE = {"follow": 0.03, "top": 0.08}


def torso_position(env: Any) -> np.ndarray:
    """The world (x, y, z), shape (3,), of the body the follow camera tracks: the body named
    ``torso`` (the ant tasks), else the first body after the world (gymnasium-robotics' point mass)."""
    model, data = env.unwrapped.model, env.unwrapped.data
    names = [model.body(i).name for i in range(model.nbody)]
    return np.array(data.xpos[names.index("torso") if "torso" in names else 1], dtype=float)


def follow_azimuth(start: np.ndarray, target: np.ndarray | None) -> float:
    """The follow camera's azimuth in degrees (MuJoCo's: the direction it looks in, counterclockwise
    from +x): from the torso's ``start`` (x, y, ...) towards ``target``; 90 (+y, the top view's up)
    without a target or when the two coincide."""
    if target is None or np.allclose(target[:2], start[:2]):
        return 90.0
    return float(np.degrees(np.arctan2(target[1] - start[1], target[0] - start[0])))


def aim_follow_camera(camera: Any, lookat: np.ndarray, azimuth: float) -> None:
    """Point a ``mujoco.MjvCamera`` at ``lookat`` (3,) as a free camera from :data:`FOLLOW_DISTANCE`
    away, :data:`FOLLOW_ELEVATION` degrees down, looking along ``azimuth``."""
    import mujoco

    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = lookat
    camera.distance, camera.elevation, camera.azimuth = FOLLOW_DISTANCE, FOLLOW_ELEVATION, azimuth


def count_frames(path: str | os.PathLike) -> int:
    """The frames ``path`` holds, read back one at a time (a GIF writer merges identical
    consecutive frames, so this can be fewer than were rendered)."""
    import imageio.v3 as iio

    return sum(1 for _ in iio.imiter(path))


def record_episode(model: Any, env: Any, out: str | os.PathLike, n_steps: int = 500, seed: int = 0, fps: int = 30,
                   deterministic: bool = True, camera: str = "follow") -> int:
    """Play up to ``n_steps`` steps of ``model`` on ``env`` (a ``GoalConditionedAntWrapper`` made with
    ``render_mode="rgb_array"``) with a progress display (:func:`~sb3_hrl2e.common.progress.progress`),
    render each from ``camera`` (:data:`CAMERAS`) with the markers drawn and write the frames to
    ``out`` (``.mp4`` or ``.gif``, by suffix). Returns the number of frames rendered."""
    import imageio
    import mujoco

    from sb3_hrl2e.common.progress import progress
    from sb3_hrl2e.zoo.trajectories import absolute_subgoal

    if camera not in CAMERAS:
        raise ValueError(f"camera {camera!r}: expected one of {CAMERAS}")
    viewer = env.unwrapped.mujoco_renderer._get_viewer("rgb_array")
    radius = MARKER_SCALE[camera] * float(env.goal_space.high[0])
    target = _target(env)
    obs, _ = env.reset(seed=seed)
    azimuth = follow_azimuth(torso_position(env), target)
    state, start, frames = None, np.ones(1, dtype=bool), []
    with progress(total=n_steps, desc=f"recording {os.fspath(out)}", unit="frame") as bar:
        for _ in range(n_steps):
            action, state = model.predict(obs[None], state=state, episode_start=start, deterministic=deterministic)
            start = np.zeros(1, dtype=bool)
            if camera == "follow":
                aim_follow_camera(viewer.cam, torso_position(env), azimuth)
            if target is not None:
                viewer.add_marker(pos=marker_position(target, radius), size=np.full(3, 1.25 * radius),
                                  rgba=np.array([0.1, 0.8, 0.1, 0.6]), type=mujoco.mjtGeom.mjGEOM_SPHERE)
            if state is not None:  # f(s_t) + g_t (HRL2E, HIRO) or HAC's subgoal: where the low level is sent
                viewer.add_marker(pos=marker_position(absolute_subgoal(state), radius), size=np.full(3, radius),
                                  rgba=np.array([0.9, 0.1, 0.1, 0.8]), type=mujoco.mjtGeom.mjGEOM_SPHERE)
            frames.append(env.render())
            bar.update()
            obs, _, terminated, truncated, _ = env.step(action[0])
            if terminated or truncated:
                break
    out = os.fspath(out)
    if out.endswith(".gif"):
        imageio.mimsave(out, frames, duration=1000 / fps, loop=0)
    else:
        imageio.mimsave(out, frames, fps=fps, macro_block_size=1)
    return len(frames)
