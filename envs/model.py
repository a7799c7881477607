"""Build the MuJoCo model of a HIRO ant task from gymnasium's ant asset with ``mujoco.MjSpec``.

Edits to gymnasium's ``ant.xml`` (REFERENCE.md, "Ant model"): timestep 0.02 s, RK4 integrator,
every motor ``ctrlrange [-30, 30]`` with gear 1. Walls are 8 x 8 x 4 boxes at the cell centres
given by :func:`envs.layouts.cell_xy`. A movable block ``"M"`` is a body with two slide joints
(x and y) added after the ant, so the ant keeps qpos[:15] and qvel[:14].
"""

from __future__ import annotations

import os

import gymnasium
import mujoco

from envs.layouts import BLOCK, CELL_SIZE, WALL, WALL_HEIGHT, cell_xy, cells_of

ANT_XML = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", "ant.xml")

TIMESTEP = 0.02
CTRL_LIMIT = 30.0

# Collision bits: the ant (contype 1, conaffinity 0) touches the floor and the walls; the block
# touches the ant and the walls but not the floor.
FLOOR_CONTYPE, FLOOR_CONAFFINITY = 4, 1
WALL_CONTYPE, WALL_CONAFFINITY = 1, 3
BLOCK_CONTYPE, BLOCK_CONAFFINITY = 2, 1

# deviation: HIRO's block (mass 2e-4) rubs on the floor; ours stands on it without contact (see
# the collision bits) and is slowed by viscous joint damping instead, which keeps RK4 at dt 0.02
# stable. It is slightly smaller than
# a cell so it does not catch on the corners of neighbouring walls.
BLOCK_MASS = 0.5
BLOCK_DAMPING = 1.0
BLOCK_SHRINK = 0.98


def build_ant_maze_spec(maze_map: list[list], cell_size: float = CELL_SIZE) -> mujoco.MjSpec:
    """Return the edited ant spec with the walls (and block, if any) of ``maze_map`` added.

    Wall geoms are named ``wall_{i}_{j}``; the block body is ``block_{i}_{j}`` with slide joints
    ``block_{i}_{j}_x`` / ``_y`` and geom ``block_{i}_{j}_geom``.
    """
    spec = mujoco.MjSpec.from_file(ANT_XML)
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    for actuator in spec.actuators:
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.ctrlrange = [-CTRL_LIMIT, CTRL_LIMIT]
        actuator.gear = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]

    floor = spec.geom("floor")
    floor.contype, floor.conaffinity = FLOOR_CONTYPE, FLOOR_CONAFFINITY

    half = cell_size / 2
    half_height = WALL_HEIGHT / 2
    for i, j in cells_of(maze_map, WALL):
        x, y = cell_xy(maze_map, i, j, cell_size)
        spec.worldbody.add_geom(
            name=f"wall_{i}_{j}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=[x, y, half_height],
            size=[half, half, half_height],
            contype=WALL_CONTYPE,
            conaffinity=WALL_CONAFFINITY,
            rgba=[0.4, 0.4, 0.4, 1.0],
        )
    for i, j in cells_of(maze_map, BLOCK):
        _add_block(spec, f"block_{i}_{j}", cell_xy(maze_map, i, j, cell_size), half * BLOCK_SHRINK)
    return spec


def _add_block(spec: mujoco.MjSpec, name: str, xy, half_size: float) -> None:
    """Add a movable box body with x and y slide joints at ``xy`` (shape (2,))."""
    half_height = WALL_HEIGHT / 2
    body = spec.worldbody.add_body(name=name, pos=[xy[0], xy[1], half_height])
    for axis_name, axis in (("x", [1.0, 0.0, 0.0]), ("y", [0.0, 1.0, 0.0])):
        body.add_joint(
            name=f"{name}_{axis_name}",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=axis,
            damping=BLOCK_DAMPING,
            armature=0.0,
            limited=mujoco.mjtLimited.mjLIMITED_FALSE,
        )
    body.add_geom(
        name=f"{name}_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half_size, half_size, half_height],
        mass=BLOCK_MASS,
        contype=BLOCK_CONTYPE,
        conaffinity=BLOCK_CONAFFINITY,
        rgba=[0.9, 0.1, 0.1, 1.0],
    )
