"""Pictures of the ant tasks (README and docs): the maze, the ant at its start, the target's success
region drawn to scale (radius 5: a flat green disc on the planar tasks, a green ball around AntFall's
3-D target) and the blocks. Every task top-down (``<task>.png``); AntFall also from the side
(``AntFall_side.png``), where the platform, the chasm and the block stand out.

    MUJOCO_GL=egl python scripts/render_tasks.py --out docs/tasks
"""

from __future__ import annotations

import argparse
import pathlib

import gymnasium
import imageio
import mujoco
import numpy as np

import envs
from envs.ant_maze import SUCCESS_DISTANCE


# A free camera from the +x side, above the walls and turned 30 degrees towards the start, looking
# down 50 degrees at the chasm's middle: the platform's height, the chasm's floor and the block show.
SIDE_VIEWS = {"AntFall": {"azimuth": 150.0, "elevation": -50.0, "distance": 46.0, "lookat": np.array([4.0, 12.0, 3.0])}}


def render_task(env_id: str, size: int = 480, view: dict | None = None) -> np.ndarray:
    """One (size, size, 3) uint8 frame of ``env_id`` right after ``reset(seed=0)``, from the env's
    top-down camera (or with ``view``'s azimuth, elevation, distance and lookat instead), with the target's
    success region: a flat disc on the floor for a planar target, a ball around a 3-D one."""
    env = gymnasium.make(env_id, render_mode="rgb_array", width=size, height=size)
    env.reset(seed=0)
    viewer = env.unwrapped.mujoco_renderer._get_viewer("rgb_array")
    for key, value in (view or {}).items():
        setattr(viewer.cam, key, value)
    target = np.asarray(env.unwrapped.target, dtype=float)
    if target.size == 3:
        viewer.add_marker(pos=target, size=np.full(3, SUCCESS_DISTANCE), rgba=np.array([0.1, 0.8, 0.1, 0.3]),
                          type=mujoco.mjtGeom.mjGEOM_SPHERE)
    else:
        viewer.add_marker(pos=np.array([*target, 0.05]), size=np.array([SUCCESS_DISTANCE, SUCCESS_DISTANCE, 0.05]),
                          rgba=np.array([0.1, 0.8, 0.1, 0.5]), type=mujoco.mjtGeom.mjGEOM_CYLINDER)
    frame = env.render()
    env.close()
    return frame


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("docs/tasks"))
    parser.add_argument("--size", type=int, default=480)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for short, env_id in envs.ENV_IDS.items():
        path = args.out / f"{short}.png"
        imageio.imwrite(path, render_task(env_id, args.size))
        print(f"wrote {path}")
        if short in SIDE_VIEWS:
            path = args.out / f"{short}_side.png"
            imageio.imwrite(path, render_task(env_id, args.size, SIDE_VIEWS[short]))
            print(f"wrote {path}")


if __name__ == "__main__":
    main()
