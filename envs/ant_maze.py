"""The HIRO ant tasks AntMaze, AntPush and AntFall, and the HRL2E authors' AntMaze, on gymnasium's ``MujocoEnv``.

As in HIRO's code (tensorflow/models ``research/efficient-hrl/environments/{maze_env,ant}.py``)
and the HRL2E authors' copy (github qin-you/HRL2E at 8bc8424, ``environments/``); HIRO paper
(Nachum et al. 2018) App. C, HRL2E paper Sec. V-A:

- geometry: 8 x 8 cells, walls 4 high, cell (i, j) centred at ``(8 j - x0, 8 i - y0)`` so the ant
  starts at (0, 0); targets AntMaze (0, 16), AntPush (0, 19), AntFall (0, 27, 4.5) (x, y, z);
- ant: 8 motors with ctrl in [-30, 30] and gear 1, timestep 0.02 s, RK4, frame_skip 5;
- observation (30,): ant qpos[:15] + qvel[:14] + [0.001 t], t = steps since reset; the AntPush
  and AntFall blocks are not observed;
- reward: ``-||p - target||`` with p the torso's first ``len(target)`` coordinates, (x, y) or, on
  AntFall, (x, y, z); success: that distance <= 5;
- the block (AntPush, AntFall) is in ``info`` only, not in the observation: where it is from its
  start and whether it has left its cell, so that an evaluation can tell whether the ant pushed it;
- reset: qpos += U(-0.1, 0.1), qvel += 0.1 N(0, 1) on the ant's joints only.
"""

from __future__ import annotations

import mujoco
import numpy as np
from gymnasium import spaces, utils
from gymnasium.envs.mujoco import MujocoEnv

from envs.layouts import (
    ANT_CORRIDOR_MAP,
    ANT_CORRIDOR_TARGET,
    ANT_FALL_MAP,
    ANT_FALL_TARGET,
    ANT_MAZE_HRL2E_MAP,
    ANT_MAZE_HRL2E_TARGET,
    ANT_MAZE_MAP,
    ANT_MAZE_TARGET,
    ANT_PUSH_MAP,
    ANT_PUSH_TARGET,
    BLOCK,
    CELL_SIZE,
    FALLING_BLOCK,
    cell_xy,
    cells_of,
)
from envs.model import ANT_XML, build_ant_maze_spec

ANT_NQ = 15
ANT_NV = 14
SUCCESS_DISTANCE = 5.0
TIME_SCALE = 0.001
#: the axes of ``info["block_displacement"]``, in order; a block's slide joint ``block_{i}_{j}_<axis>``
#: moves it along one of them (:func:`envs.model.build_ant_maze_spec`)
BLOCK_AXES = ("x", "y", "z")


class AntMazeEnv(MujocoEnv, utils.EzPickle):
    """HIRO's AntMaze: the ant walks from (0, 0) round a U-shaped maze to the target (0, 16).

    Observation ``Box(30,)`` float64 (see module docstring), action ``Box(-30, 30, (8,))``.
    ``info`` holds ``is_success`` (distance <= 5), ``distance``, ``x_position``, ``y_position``,
    ``z_position`` (the torso's), and on a task with a movable block (AntPush, AntFall)
    ``block_displacement`` (3,), the block centre's (x, y, z) from where it starts, and
    ``block_left_cell``, whether that centre has left the block's starting cell (more than half a
    cell from its start in x or y).

    ``block_start`` is the block centre's (x, y, z) at rest in its cell, None without a block.

    Class attributes read by the two-level agents: ``goal_indices``, the torso coordinates of the
    goal space in the observation (f(s)), and ``subgoal_bound``, the half-width of the relative
    subgoal range, a number (every dimension) or one per goal dimension.

    :param terminate_on_success: end the episode at the first successful step (HRAC / HRL2E
        code). ``False`` gives HIRO's evaluation protocol, where success is judged at the last
        step of a fixed-length episode.
    :param reset_noise_scale: half-width of the uniform qpos noise and std of the Gaussian qvel
        noise at reset (0.1 in HIRO).
    :param render_mode: ``None``, ``"human"``, ``"rgb_array"`` or ``"depth_array"``.
    :param width: rendered frame width.
    :param height: rendered frame height.
    """

    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 10}

    MAZE_MAP = ANT_MAZE_MAP
    TARGET = ANT_MAZE_TARGET

    goal_indices = (0, 1)
    subgoal_bound = 10.0
    cell_size = CELL_SIZE

    def __init__(
        self,
        terminate_on_success: bool = True,
        reset_noise_scale: float = 0.1,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
    ):
        utils.EzPickle.__init__(self, terminate_on_success, reset_noise_scale, render_mode, width, height)
        self.terminate_on_success = terminate_on_success
        self.reset_noise_scale = reset_noise_scale
        self.maze_map = [list(row) for row in self.MAZE_MAP]
        self.target = np.array(self.TARGET, dtype=np.float64)
        self._t = 0
        observation_space = spaces.Box(-np.inf, np.inf, shape=(ANT_NQ + ANT_NV + 1,), dtype=np.float64)
        MujocoEnv.__init__(
            self,
            ANT_XML,
            frame_skip=5,
            observation_space=observation_space,
            render_mode=render_mode,
            width=width,
            height=height,
            default_camera_config=self._camera_config(),
        )
        self.block_start, self._block_joints = self._find_block()

    def cell_xy(self, i: int, j: int) -> np.ndarray:
        """Centre (x, y), shape (2,), of maze cell (row ``i``, col ``j``)."""
        return cell_xy(self.maze_map, i, j, self.cell_size)

    def _find_block(self) -> tuple[np.ndarray | None, list[tuple[int, int]]]:
        """The movable block's start (x, y, z) and, per slide joint, (its axis in :data:`BLOCK_AXES`,
        its qpos address); ``(None, [])`` on a maze without a block.

        :raises ValueError: when the maze has more than one block (``info`` describes one)
        """
        cells = cells_of(self.maze_map, BLOCK) + cells_of(self.maze_map, FALLING_BLOCK)
        if not cells:
            return None, []
        if len(cells) > 1:
            raise ValueError(f"{type(self).__name__}: info['block_displacement'] describes one block; "
                             f"the maze has {len(cells)}, at {cells}")
        name = "block_{}_{}".format(*cells[0])
        joints = []
        for axis, axis_name in enumerate(BLOCK_AXES):
            joint = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_{axis_name}")
            if joint >= 0:
                joints.append((axis, int(self.model.jnt_qposadr[joint])))
        return np.array(self.model.body(name).pos, dtype=np.float64), joints

    def block_displacement(self) -> np.ndarray:
        """The block centre's (x, y, z) from its start, shape (3,): its slide joints' positions, 0
        along an axis it does not slide in.

        :raises ValueError: on a task without a block
        """
        if self.block_start is None:
            raise ValueError(f"{type(self).__name__} has no movable block")
        displacement = np.zeros(len(BLOCK_AXES))
        for axis, address in self._block_joints:
            displacement[axis] = self.data.qpos[address]
        return displacement

    def _camera_config(self) -> dict:
        """A top-down free camera looking at the centre of the maze."""
        rows, cols = len(self.MAZE_MAP), len(self.MAZE_MAP[0])
        centre = (self.cell_xy(0, 0) + self.cell_xy(rows - 1, cols - 1)) / 2
        return {
            "lookat": np.array([centre[0], centre[1], 0.0]),
            "distance": 1.6 * self.cell_size * max(rows, cols),
            "elevation": -90.0,
            "azimuth": 90.0,
        }

    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """Compile the maze model from the edited ant spec instead of loading ``ant.xml``."""
        model = build_ant_maze_spec(self.MAZE_MAP, self.cell_size).compile()
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, mujoco.MjData(model)

    def step(self, action: np.ndarray):
        """Apply ``action`` (8,) for ``frame_skip`` physics steps; return the gymnasium 5-tuple."""
        self.do_simulation(action, self.frame_skip)
        self._t += 1
        info = self._get_info()
        terminated = bool(self.terminate_on_success and info["is_success"])
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), -info["distance"], terminated, False, info

    def reset_model(self) -> np.ndarray:
        """Reset the ant's joints with noise (the block returns to its cell); return obs (30,)."""
        qpos = self.init_qpos.copy()
        qvel = self.init_qvel.copy()
        scale = self.reset_noise_scale
        qpos[:ANT_NQ] += self.np_random.uniform(low=-scale, high=scale, size=ANT_NQ)
        qvel[:ANT_NV] += scale * self.np_random.standard_normal(ANT_NV)
        self.set_state(qpos, qvel)
        self._t = 0
        return self._get_obs()

    def _get_reset_info(self) -> dict:
        """Same keys as the step ``info``."""
        return self._get_info()

    def _get_obs(self) -> np.ndarray:
        """Ant qpos[:15], qvel[:14] and 0.001 * t, shape (30,)."""
        return np.concatenate(
            [self.data.qpos[:ANT_NQ], self.data.qvel[:ANT_NV], [TIME_SCALE * self._t]]
        ).astype(np.float64)

    def _get_info(self) -> dict:
        """Torso position, distance to the target over the target's coordinates and ``is_success``
        (distance <= 5); with a block, its displacement and whether it left its cell."""
        x, y, z = self.data.qpos[:3]
        distance = float(np.linalg.norm(self.data.qpos[: self.target.size] - self.target))
        info = {
            "is_success": distance <= SUCCESS_DISTANCE,
            "distance": distance,
            "x_position": float(x),
            "y_position": float(y),
            "z_position": float(z),
        }
        if self.block_start is not None:
            displacement = self.block_displacement()
            info["block_displacement"] = displacement
            info["block_left_cell"] = bool(np.abs(displacement[:2]).max() > self.cell_size / 2)
        return info


class AntMazeHRL2EEnv(AntMazeEnv):
    """The HRL2E authors' AntMaze (HRL2E paper Fig. 2(a) and Fig. 3(a)): HIRO's AntMaze with the
    inner wall reduced to the single cell (2, 1), so the ant can cut through cells (2, 2) and
    (2, 3) to the target (0, 16). Same spaces, reward, info and episode length as :class:`AntMazeEnv`.
    """

    MAZE_MAP = ANT_MAZE_HRL2E_MAP
    TARGET = ANT_MAZE_HRL2E_TARGET


class AntCorridorEnv(AntMazeEnv):
    """A diagnostic task, not one of the paper's: the HRL2E authors' maze with the target at
    (16, 0), straight ahead of the start along the open corridor of row 1 (success within 5;
    500-step episodes). No wall is in the way and the distance reward is not deceptive, so it asks
    only whether the two-level ant learns to walk to a target, in about a third of AntMaze's time.
    """

    MAZE_MAP = ANT_CORRIDOR_MAP
    TARGET = ANT_CORRIDOR_TARGET


class AntPushEnv(AntMazeEnv):
    """HIRO's AntPush: a block at the ``"M"`` cell must be pushed aside to reach (0, 19).

    The block (a full cell, mass 0.0002, resting on the floor) slides in x and y, collides with
    the ant, the walls and the floor, and is not observed; the ant keeps qpos[:15] / qvel[:14].
    Same spaces and reward as :class:`AntMazeEnv`; its ``info`` has the block's (``block_displacement``,
    ``block_left_cell``).
    """

    MAZE_MAP = ANT_PUSH_MAP
    TARGET = ANT_PUSH_TARGET


class AntFallEnv(AntMazeEnv):
    """HIRO's AntFall (Nachum et al. 2018, App. C), as the HRL2E authors build it (github
    qin-you/HRL2E at 8bc8424: ``environments/maze_env_utils.py`` ``construct_maze('Fall')``,
    ``environments/maze_env.py``): the maze stands on a platform 4 high with a chasm across row 3;
    the ant, starting on the platform at (0, 0, 4.75), must push the falling block of cell (2, 2)
    8 units along +y so that it drops into the chasm and bridges it, then cross to the target
    (0, 27, 4.5) on the far platform.

    The goal space is three-dimensional: ``goal_indices = (0, 1, 2)`` (torso x, y, z), subgoal bound
    (10, 10, 0.5) (``run.py`` ``max_goal_dict['AntFall']``, ``train_param_hiro.csv`` row 2
    ``goal_dim`` 3). Reward and success use the 3-D distance to the target (``hiro.py``
    ``dense_reward`` and ``success_judge`` on ``state[:goal_dim]``, lines 276-295), so an ant in the
    chasm below the target is ~4 away in z alone. The block is not observed (``observe_blocks``
    False, ``create_maze_env.py``); 1000-step episodes (``train_param_hiro.csv`` row 2).
    Same spaces and info as :class:`AntMazeEnv`, the block's included (``block_displacement`` in
    y and z).
    """

    MAZE_MAP = ANT_FALL_MAP
    TARGET = ANT_FALL_TARGET

    goal_indices = (0, 1, 2)
    subgoal_bound = (10.0, 10.0, 0.5)
