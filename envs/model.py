"""Build the MuJoCo model of an ant maze from gymnasium's ant asset with ``mujoco.MjSpec``.

The result matches the HRL2E authors' model (github qin-you/HRL2E at 8bc8424:
``environments/assets/ant.xml`` for the ant, ``environments/maze_env.py`` for walls and block),
itself HIRO's (tensorflow/models ``research/efficient-hrl/environments``). Edits to gymnasium's
``ant.xml``:

- timestep 0.02 s, RK4 integrator, every motor ``ctrlrange [-30, 30]`` with gear 1;
- contact softness ``solimp = (0.8, 0.8, 0.01)`` on every geom (the authors' default geom; gymnasium's
  file leaves MuJoCo's ``(0.9, 0.95, 0.001)``), or ``(0.995, 0.995, 0.01)`` on every geom when the
  maze has a movable block (``maze_env.py``: "better contact detection");
- walls: 8 x 8 x 4 boxes at the cell centres of :func:`envs.layouts.cell_xy`, ``contype 1,
  conaffinity 1``;
- a movable block ``"M"``: a full-cell box resting on the floor, mass 0.0002, two slide joints (x,
  y) with damping 0 and armature 0, colliding with the floor, walls and ant; it is added after the
  ant, so the ant keeps qpos[:15] and qvel[:14].

Compared with the compiled authors' ``ant.xml`` (checked with ``mujoco.MjModel`` field by field:
geom friction, margin, solref, solimp, condim, contype/conaffinity, sizes, body masses and
inertias, joint ranges, armature, damping, actuator order, gear and ctrlrange, options) what still
differs is cosmetic: gymnasium's floor has a checker material and the torso a ``track`` camera.
"""

from __future__ import annotations

import os

import gymnasium
import mujoco

from envs.layouts import BLOCK, CELL_SIZE, WALL, WALL_HEIGHT, cell_xy, cells_of

ANT_XML = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", "ant.xml")

TIMESTEP = 0.02
CTRL_LIMIT = 30.0

# MuJoCo's 5-number solimp with the authors' first three values (the last two are MuJoCo's defaults).
ANT_SOLIMP = (0.8, 0.8, 0.01, 0.5, 2.0)
BLOCK_SOLIMP = (0.995, 0.995, 0.01, 0.5, 2.0)
BLOCK_MASS = 0.0002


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

    half = cell_size / 2
    half_height = WALL_HEIGHT / 2
    for i, j in cells_of(maze_map, WALL):
        x, y = cell_xy(maze_map, i, j, cell_size)
        spec.worldbody.add_geom(
            name=f"wall_{i}_{j}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=[x, y, half_height],
            size=[half, half, half_height],
            contype=1,
            conaffinity=1,
            rgba=[0.4, 0.4, 0.4, 1.0],
        )
    blocks = cells_of(maze_map, BLOCK)
    for i, j in blocks:
        _add_block(spec, f"block_{i}_{j}", cell_xy(maze_map, i, j, cell_size), half)
    solimp = BLOCK_SOLIMP if blocks else ANT_SOLIMP
    for geom in spec.geoms:
        geom.solimp = solimp
    return spec


def _add_block(spec: mujoco.MjSpec, name: str, xy, half_size: float) -> None:
    """Add a movable box body resting on the floor at ``xy`` (shape (2,)), with x and y slide joints."""
    half_height = WALL_HEIGHT / 2
    body = spec.worldbody.add_body(name=name, pos=[xy[0], xy[1], half_height])
    for axis_name, axis in (("x", [1.0, 0.0, 0.0]), ("y", [0.0, 1.0, 0.0])):
        body.add_joint(
            name=f"{name}_{axis_name}",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=axis,
            damping=0.0,
            armature=0.0,
            limited=mujoco.mjtLimited.mjLIMITED_FALSE,
        )
    body.add_geom(
        name=f"{name}_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half_size, half_size, half_height],
        mass=BLOCK_MASS,
        contype=1,
        conaffinity=1,
        rgba=[0.9, 0.1, 0.1, 1.0],
    )
