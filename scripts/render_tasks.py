"""Top-down pictures of the ant tasks (README and docs): the maze, the ant at its start, the
target (green sphere, radius 5 = the success distance drawn to scale) and, on AntPush, the block.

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


def render_task(env_id: str, size: int = 480) -> np.ndarray:
    """One (size, size, 3) uint8 frame of ``env_id`` right after ``reset(seed=0)``, from the env's
    top-down camera, with the target's success disc drawn as a flat green cylinder."""
    env = gymnasium.make(env_id, render_mode="rgb_array", width=size, height=size)
    env.reset(seed=0)
    viewer = env.unwrapped.mujoco_renderer._get_viewer("rgb_array")
    target = env.unwrapped.target
    viewer.add_marker(pos=np.array([*target, 0.05]), size=np.array([SUCCESS_DISTANCE, SUCCESS_DISTANCE, 0.05]),
                      rgba=np.array([0.1, 0.8, 0.1, 0.5]), type=mujoco.mjtGeom.mjGEOM_CYLINDER)
    frame = env.render()
    env.close()
    return frame


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("docs/tasks"))
    parser.add_argument("--size", type=int, default=480)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for short, env_id in envs.ENV_IDS.items():
        path = args.out / f"{short}.png"
        imageio.imwrite(path, render_task(env_id, args.size))
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
