"""Maze layouts and cell geometry of the HIRO ant tasks and of the HRL2E authors' AntMaze.

Layouts from HIRO's code (tensorflow/models, ``research/efficient-hrl/environments/maze_env_utils.py``,
``construct_maze``) and the HRL2E authors' copy of it (github qin-you/HRL2E,
``environments/maze_env_utils.py`` at 8bc8424, the only version of that file), where AntMaze
differs: its row 2 is ``[1, 1, 0, 0, 1]``, a single inner wall cell instead of HIRO's U wall.
Cells are listed row by row with ``1`` = wall,
``0`` = free, ``"r"`` = start, ``"M"`` = movable block (sliding in x and y), ``"M_yz"`` = falling
block (sliding in y and z) and ``-1`` = chasm (no floor under it: a maze with a chasm stands on a
platform ``PLATFORM_HEIGHT`` high, ``maze_env.py``). Cells are 8 x 8 (maze_size_scaling 8)
and the cell at (row i, col j) has its centre at ``x = 8 j - x0``, ``y = 8 i - y0`` where
``(x0, y0)`` is the centre of the start cell, so the ant starts at (0, 0) and y grows with the row
index (the opposite of gymnasium-robotics' convention).
"""

from __future__ import annotations

import numpy as np

WALL = 1
FREE = 0
START = "r"
BLOCK = "M"
FALLING_BLOCK = "M_yz"
CHASM = -1

CELL_SIZE = 8.0
WALL_HEIGHT = 4.0
# A maze with a chasm is raised by maze_height * maze_size_scaling = 0.5 * 8 (the HRL2E authors'
# environments/maze_env.py at 8bc8424, lines 75-78: ``height_offset = height * size_scaling``).
PLATFORM_HEIGHT = 4.0

ANT_MAZE_MAP = [
    [1, 1, 1, 1, 1],
    [1, START, 0, 0, 1],
    [1, 1, 1, 0, 1],
    [1, 0, 0, 0, 1],
    [1, 1, 1, 1, 1],
]
ANT_MAZE_TARGET = (0.0, 16.0)

# The HRL2E authors' AntMaze, on which the HRL2E paper's Fig. 3 was measured: the ant still starts
# in the top-left cell and the target is the same, but only cell (2, 1) separates them.
ANT_MAZE_HRL2E_MAP = [
    [1, 1, 1, 1, 1],
    [1, START, 0, 0, 1],
    [1, 1, 0, 0, 1],
    [1, 0, 0, 0, 1],
    [1, 1, 1, 1, 1],
]
ANT_MAZE_HRL2E_TARGET = ANT_MAZE_TARGET

# A diagnostic task, not a paper task: the authors' maze with the target straight ahead of the start,
# at the far end of row 1's open corridor (cell (1, 3)); no wall between them.
ANT_CORRIDOR_MAP = ANT_MAZE_HRL2E_MAP
ANT_CORRIDOR_TARGET = (16.0, 0.0)

ANT_PUSH_MAP = [
    [1, 1, 1, 1, 1],
    [1, 0, START, 1, 1],
    [1, 0, BLOCK, 0, 1],
    [1, 1, 0, 1, 1],
    [1, 1, 1, 1, 1],
]
ANT_PUSH_TARGET = (0.0, 19.0)

# HIRO's AntFall, as the HRL2E authors build it (environments/maze_env_utils.py at 8bc8424,
# construct_maze('Fall'), lines 57-65): the ant starts on the platform, row 3 is a chasm, and the
# falling block in cell (2, 2) can be pushed along +y into the chasm's column 2 to bridge it. The
# target is 3-D, (x, y, z) on the far side's platform (utils.py get_target_position, lines 94-95).
ANT_FALL_MAP = [
    [1, 1, 1, 1],
    [1, START, 0, 1],
    [1, 0, FALLING_BLOCK, 1],
    [1, CHASM, CHASM, 1],
    [1, 0, 0, 1],
    [1, 1, 1, 1],
]
ANT_FALL_TARGET = (0.0, 27.0, 4.5)


def cells_of(maze_map: list[list], kind) -> list[tuple[int, int]]:
    """Return the (row, col) indices of every cell of ``maze_map`` equal to ``kind``, row by row."""
    return [(i, j) for i, row in enumerate(maze_map) for j, cell in enumerate(row) if cell == kind]


def start_cell(maze_map: list[list]) -> tuple[int, int]:
    """Return the (row, col) of the single start cell ``"r"`` of ``maze_map``."""
    (cell,) = cells_of(maze_map, START)
    return cell


def cell_xy(maze_map: list[list], i: int, j: int, cell_size: float = CELL_SIZE) -> np.ndarray:
    """Centre (x, y), shape (2,), of cell (row ``i``, col ``j``): ``(s j - x0, s i - y0)``.

    ``(x0, y0)`` is the centre of the start cell in the same formula, so the start is (0, 0)
    (HIRO's ``maze_env.py``: ``pos = (j * size_scaling - torso_x, i * size_scaling - torso_y)``).
    """
    i0, j0 = start_cell(maze_map)
    return np.array([cell_size * (j - j0), cell_size * (i - i0)], dtype=np.float64)
