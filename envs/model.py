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
  ant, so the ant keeps qpos[:15] and qvel[:14];
- a maze with a chasm (``-1`` cells, AntFall) is raised on a platform (``maze_env.py`` lines 59,
  75-80, 93-109): a box ``PLATFORM_HEIGHT`` = 4 high under every other cell (walls and the block's
  cell included), the walls and blocks lifted by 4, the ant's torso starting at z = 0.75 + 4; the
  chasm's floor is the ground plane (z = 0);
- a falling block ``"M_yz"`` (lines 128-199, ``falling``): shrunk to 0.99 of a cell so it fits
  through the gap, mass 0.001, slide joints in y (range +-8, one cell) and z (range [-4, 0], down
  to the ground), both limited with margin 0.01, damping 0 and armature 0; pushed 8 along +y from
  cell (2, 2) it stands over the chasm and drops 4, its top flush with the platform.

Compared with the compiled authors' ``ant.xml`` (checked with ``mujoco.MjModel`` field by field:
geom friction, margin, solref, solimp, condim, contype/conaffinity, sizes, body masses and
inertias, joint ranges, armature, damping, actuator order, gear and ctrlrange, options) what still
differs is cosmetic: gymnasium's floor has a checker material and the torso a ``track`` camera.
"""

from __future__ import annotations

import os

import gymnasium
import mujoco

from envs.layouts import BLOCK, CELL_SIZE, CHASM, FALLING_BLOCK, PLATFORM_HEIGHT, WALL, WALL_HEIGHT, cell_xy, cells_of

ANT_XML = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", "ant.xml")

TIMESTEP = 0.02
CTRL_LIMIT = 30.0

# MuJoCo's 5-number solimp with the authors' first three values (the last two are MuJoCo's defaults).
ANT_SOLIMP = (0.8, 0.8, 0.01, 0.5, 2.0)
BLOCK_SOLIMP = (0.995, 0.995, 0.01, 0.5, 2.0)
BLOCK_MASS = 0.0002
# maze_env.py lines 133-137, 156: "falling" blocks are shrunk slightly and heavier, to fall easily
# through a gap in the platform.
FALLING_BLOCK_SHRINK = 0.99
FALLING_BLOCK_MASS = 0.001
JOINT_LIMIT_MARGIN = 0.01
_AXES = {"x": [1.0, 0.0, 0.0], "y": [0.0, 1.0, 0.0], "z": [0.0, 0.0, 1.0]}


def build_ant_maze_spec(maze_map: list[list], cell_size: float = CELL_SIZE) -> mujoco.MjSpec:
    """Return the edited ant spec with the walls (and block, platform, if any) of ``maze_map`` added.

    Wall geoms are named ``wall_{i}_{j}``, platform geoms ``platform_{i}_{j}``; the block body is
    ``block_{i}_{j}`` with slide joints ``block_{i}_{j}_x`` / ``_y`` (``"M"``) or ``_y`` / ``_z``
    (``"M_yz"``) and geom ``block_{i}_{j}_geom``.
    """
    spec = mujoco.MjSpec.from_file(ANT_XML)
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    for actuator in spec.actuators:
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.ctrlrange = [-CTRL_LIMIT, CTRL_LIMIT]
        actuator.gear = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]

    half = cell_size / 2
    elevated = bool(cells_of(maze_map, CHASM))
    base = PLATFORM_HEIGHT if elevated else 0.0
    if elevated:
        torso = spec.body("torso")
        torso.pos = [torso.pos[0], torso.pos[1], torso.pos[2] + base]
        for i, row in enumerate(maze_map):
            for j, cell in enumerate(row):
                if cell != CHASM:
                    _add_box(spec, f"platform_{i}_{j}", cell_xy(maze_map, i, j, cell_size), half, 0.0, base,
                             [0.9, 0.9, 0.9, 1.0])
    for i, j in cells_of(maze_map, WALL):
        _add_box(spec, f"wall_{i}_{j}", cell_xy(maze_map, i, j, cell_size), half, base, WALL_HEIGHT,
                 [0.4, 0.4, 0.4, 1.0])
    blocks = cells_of(maze_map, BLOCK)
    for i, j in blocks:
        _add_block(spec, f"block_{i}_{j}", cell_xy(maze_map, i, j, cell_size), half, base, ("x", "y"))
    falling = cells_of(maze_map, FALLING_BLOCK)
    for i, j in falling:
        _add_block(spec, f"block_{i}_{j}", cell_xy(maze_map, i, j, cell_size), half, base, ("y", "z"))
    solimp = BLOCK_SOLIMP if blocks or falling else ANT_SOLIMP
    for geom in spec.geoms:
        geom.solimp = solimp
    return spec


def _add_box(spec: mujoco.MjSpec, name: str, xy, half_size: float, bottom: float, height: float, rgba) -> None:
    """Add a static box geom over the cell at ``xy`` (shape (2,)) from z = ``bottom`` up by ``height``."""
    spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[xy[0], xy[1], bottom + height / 2],
        size=[half_size, half_size, height / 2],
        contype=1,
        conaffinity=1,
        rgba=rgba,
    )


def _add_block(spec: mujoco.MjSpec, name: str, xy, half_size: float, bottom: float, axes: tuple[str, ...]) -> None:
    """Add a movable box body resting at z = ``bottom`` at ``xy`` (shape (2,)), sliding along ``axes``.

    ``("x", "y")``: the AntPush block, a full cell, unlimited joints. With ``"z"`` (AntFall's
    ``("y", "z")``) a falling block: 0.99 of a cell, x and y limited to one cell either way and z
    to ``[-bottom, 0]`` (down to the ground), as ``maze_env.py`` lines 161-199.
    """
    half_height = WALL_HEIGHT / 2
    falling = "z" in axes
    body = spec.worldbody.add_body(name=name, pos=[xy[0], xy[1], bottom + half_height])
    cell = 2 * half_size
    falling_range = {"x": [-cell, cell], "y": [-cell, cell], "z": [-bottom, 0.0]}
    for axis_name in axes:
        joint = body.add_joint(
            name=f"{name}_{axis_name}",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=_AXES[axis_name],
            damping=0.0,
            armature=0.0,
            limited=mujoco.mjtLimited.mjLIMITED_TRUE if falling else mujoco.mjtLimited.mjLIMITED_FALSE,
        )
        if falling:
            joint.range = falling_range[axis_name]
            joint.margin = JOINT_LIMIT_MARGIN
    shrink = FALLING_BLOCK_SHRINK if falling else 1.0
    body.add_geom(
        name=f"{name}_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[shrink * half_size, shrink * half_size, half_height],
        mass=FALLING_BLOCK_MASS if falling else BLOCK_MASS,
        contype=1,
        conaffinity=1,
        rgba=[0.9, 0.1, 0.1, 1.0],
    )
