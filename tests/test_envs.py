"""The ant tasks: registration, geometry, contact parameters, reward, the AntPush and AntFall blocks,
AntFall's platform and chasm, checkers, rendering."""

import warnings

import mujoco
import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs
from envs.layouts import PLATFORM_HEIGHT

ZERO_ACTION = np.zeros(8, dtype=np.float32)

# Hand-copied from HIRO's code (tensorflow/models research/efficient-hrl: environments/maze_env_utils.py
# construct_maze, targets from context/configs/ant_maze.gin and ant_push_single.gin) and from the HRL2E
# authors' copy (qin-you/HRL2E 8bc8424, environments/maze_env_utils.py; AntFall's target and goal bound
# from utils.py get_target_position and run.py max_goal_dict), so that a wrong layout in envs/ fails
# these tests. "wall_z": the walls' centre height (AntFall's stand on the 4-high platform).
PLANAR = {"goal_indices": (0, 1), "subgoal_bound": 10.0, "wall_z": 2.0}
EXPECTED = {
    "AntMaze": {
        "walls": ["11111", "1...1", "111.1", "1...1", "11111"],
        "start": (1, 1),
        "target": (0.0, 16.0),
        "nq": 15,
        **PLANAR,
    },
    "AntMazeHRL2E": {
        "walls": ["11111", "1...1", "11..1", "1...1", "11111"],
        "start": (1, 1),
        "target": (0.0, 16.0),
        "nq": 15,
        **PLANAR,
    },
    "AntPush": {
        "walls": ["11111", "1..11", "1...1", "11.11", "11111"],
        "start": (1, 2),
        "target": (0.0, 19.0),
        "nq": 17,
        **PLANAR,
    },
    "AntFall": {
        "walls": ["1111", "1..1", "1..1", "1..1", "1..1", "1111"],
        "start": (1, 1),
        "target": (0.0, 27.0, 4.5),
        "nq": 17,
        "goal_indices": (0, 1, 2),
        "subgoal_bound": (10.0, 10.0, 0.5),
        "wall_z": 6.0,
    },
    # the diagnostic task: the authors' maze, the target at the end of the start's corridor (cell (1, 3))
    "AntCorridor": {
        "walls": ["11111", "1...1", "11..1", "1...1", "11111"],
        "start": (1, 1),
        "target": (16.0, 0.0),
        "nq": 15,
        **PLANAR,
    },
}


def make(name, **kwargs):
    """gymnasium.make through the short-name resolver."""
    return gymnasium.make(envs.resolve_env_id(name), **kwargs)


def teleport(env, position, block_qpos=None):
    """Put the ant's torso at ``position``, (x, y) at its start height or (x, y, z), at rest, with the
    block's joints at ``block_qpos`` (default: where they start), then take one zero-action step."""
    unwrapped = env.unwrapped
    qpos = unwrapped.init_qpos.copy()
    qpos[: len(position)] = position
    if block_qpos is not None:
        qpos[15:] = block_qpos
    unwrapped.set_state(qpos, np.zeros_like(unwrapped.init_qvel))
    return env.step(ZERO_ACTION)


def test_resolve_env_id():
    for short, full in envs.ENV_IDS.items():
        assert envs.resolve_env_id(short) == full
        assert envs.resolve_env_id(f"{short}-v0") == full
        assert envs.resolve_env_id(full) == full
    assert envs.resolve_env_id("Pendulum-v1") == "Pendulum-v1"
    assert envs.resolve_env_id("AntMaze_UMaze-v5") == "AntMaze_UMaze-v5"


def test_unknown_env_name_lists_known_names():
    with pytest.raises(ValueError, match=r"AntMaze.*AntPush"):
        envs.resolve_env_id("AntGather")


@pytest.mark.parametrize("name", list(EXPECTED))
def test_spaces_and_motors(name):
    env = make(name)
    model = env.unwrapped.model
    assert env.observation_space.shape == (30,)
    assert env.observation_space.dtype == np.float64
    assert env.action_space.shape == (8,)
    np.testing.assert_array_equal(env.action_space.low, -30.0)
    np.testing.assert_array_equal(env.action_space.high, 30.0)
    np.testing.assert_array_equal(model.actuator_gear[:, 0], 1.0)
    assert model.opt.timestep == pytest.approx(0.02)
    assert model.opt.integrator == 1  # mjINT_RK4
    assert env.unwrapped.frame_skip == 5
    assert model.nq == EXPECTED[name]["nq"]


@pytest.mark.parametrize(
    "name,steps", [("AntMaze", 1500), ("AntMazeHRL2E", 1500), ("AntPush", 1000), ("AntFall", 1000), ("AntCorridor", 500)]
)
def test_episode_length(name, steps):
    assert make(name).spec.max_episode_steps == steps
    assert make(name, max_episode_steps=500).spec.max_episode_steps == 500


@pytest.mark.parametrize("name", list(EXPECTED))
def test_reset_near_origin_and_observation(name):
    env = make(name)
    obs, info = env.reset(seed=3)
    assert np.linalg.norm(obs[:2]) <= 0.2
    assert obs[-1] == 0.0
    np.testing.assert_array_equal(obs[:15], env.unwrapped.data.qpos[:15])
    np.testing.assert_array_equal(obs[15:29], env.unwrapped.data.qvel[:14])
    obs, *_ = env.step(ZERO_ACTION)
    obs, *_ = env.step(ZERO_ACTION)
    assert obs[-1] == pytest.approx(0.002)


@pytest.mark.parametrize("name", list(EXPECTED))
def test_walls_where_the_cell_formula_puts_them(name):
    expected = EXPECTED[name]
    unwrapped = make(name).unwrapped
    model = unwrapped.model
    i0, j0 = expected["start"]
    wall_geoms = {model.geom(k).name for k in range(model.ngeom) if model.geom(k).name.startswith("wall_")}
    expected_walls = set()
    for i, row in enumerate(expected["walls"]):
        for j, cell in enumerate(row):
            if cell == "1":
                name_ij = f"wall_{i}_{j}"
                expected_walls.add(name_ij)
                geom = model.geom(name_ij)
                np.testing.assert_allclose(geom.pos, [8 * (j - j0), 8 * (i - i0), expected["wall_z"]])
                np.testing.assert_allclose(geom.size, [4.0, 4.0, 2.0])
    assert wall_geoms == expected_walls
    np.testing.assert_allclose(unwrapped.cell_xy(i0, j0), [0.0, 0.0])
    np.testing.assert_allclose(unwrapped.cell_xy(3, 1), [8 * (1 - j0), 8 * (3 - i0)])


@pytest.mark.parametrize("name", list(EXPECTED))
def test_target_and_teleport(name):
    expected = EXPECTED[name]
    env = make(name)
    unwrapped = env.unwrapped
    np.testing.assert_allclose(unwrapped.target, expected["target"])
    assert unwrapped.goal_indices == expected["goal_indices"]
    assert unwrapped.subgoal_bound == expected["subgoal_bound"]
    env.reset(seed=0)
    _, reward, terminated, _, info = teleport(env, unwrapped.target)
    assert info["is_success"] and terminated
    assert reward == pytest.approx(0.0, abs=0.1)
    assert reward == pytest.approx(-info["distance"])


@pytest.mark.parametrize("name,cell", [("AntMaze", (1, 3)), ("AntMazeHRL2E", (1, 3)), ("AntPush", (2, 1)), ("AntCorridor", (3, 1))])
def test_teleport_to_far_free_cell(name, cell):
    env = make(name)
    unwrapped = env.unwrapped
    env.reset(seed=0)
    xy = unwrapped.cell_xy(*cell)
    _, reward, terminated, _, info = teleport(env, xy)
    expected_distance = np.linalg.norm(xy - np.asarray(EXPECTED[name]["target"]))
    assert expected_distance > 10.0
    assert reward == pytest.approx(-expected_distance, abs=0.1)
    assert not info["is_success"] and not terminated
    assert info["x_position"] == pytest.approx(xy[0], abs=0.1)


def test_terminate_on_success_false_keeps_running():
    env = make("AntMaze", terminate_on_success=False, max_episode_steps=500)
    env.reset(seed=0)
    _, _, terminated, _, info = teleport(env, env.unwrapped.target)
    assert info["is_success"] and not terminated


def _block(env):
    """The AntPush block's body id (the block starts in cell (2, 2))."""
    return env.unwrapped.model.body("block_2_2").id


def _push_block(env, force_xy, steps):
    """Apply a constant world force to the block for ``steps`` steps; return the block x,y path."""
    unwrapped = env.unwrapped
    block = _block(env)
    unwrapped.data.xfrc_applied[block, :2] = force_xy
    path = []
    for _ in range(steps):
        env.step(ZERO_ACTION)
        path.append(unwrapped.data.xpos[block, :2].copy())
    return np.array(path)


def test_block_sits_in_its_cell_and_moves_under_a_force():
    env = make("AntPush")
    env.reset(seed=0)
    block = _block(env)
    np.testing.assert_allclose(env.unwrapped.data.xpos[block], [0.0, 8.0, 2.0])
    path = _push_block(env, [-5.0, 0.0], steps=5)
    assert path[-1, 0] < -0.5
    assert path[-1, 1] == pytest.approx(8.0, abs=0.1)


def test_block_stops_at_the_wall_face():
    env = make("AntPush")
    env.reset(seed=0)
    path = _push_block(env, [-5.0, 0.0], steps=200)
    # Wall (2, 0) has its face at x = -12; the block is a full cell (half width 4).
    face_stop = -12.0 + 4.0
    assert path[-1, 0] == pytest.approx(face_stop, abs=0.1)
    assert path[:, 0].min() > face_stop - 0.3


def test_the_ant_pushes_the_block():
    """A scripted push: the ant, placed against the block's top face, is driven at 2 units/s in +y."""
    env = make("AntPush", max_episode_steps=10_000)
    unwrapped = env.unwrapped
    env.reset(seed=0)
    qpos = unwrapped.init_qpos.copy()
    qpos[:2] = [0.0, 8.0 - 4.0 - 0.6]  # block (2, 2) centred at (0, 8), face at y = 4; torso radius 0.25
    unwrapped.set_state(qpos, np.zeros_like(unwrapped.init_qvel))
    for _ in range(40):
        qvel = unwrapped.data.qvel.copy()
        qvel[:2] = [0.0, 2.0]
        unwrapped.set_state(unwrapped.data.qpos.copy(), qvel)
        env.step(ZERO_ACTION)
    block_y = unwrapped.data.xpos[_block(env), 1]
    assert block_y - 8.0 >= 1.0


def test_random_steps_keep_antpush_finite_and_the_block_inside():
    env = make("AntPush", max_episode_steps=10_000)
    env.action_space.seed(0)
    env.reset(seed=0)
    unwrapped = env.unwrapped
    block = _block(env)
    for _ in range(10_000):
        obs, *_ = env.step(env.action_space.sample())
        assert np.isfinite(obs).all() and np.isfinite(unwrapped.data.qpos).all()
    x, y, z = unwrapped.data.xpos[block]
    # inside the outer walls: free cells span x in [-12, 12], y in [-4, 20]
    assert -12.0 <= x <= 12.0 and -4.0 <= y <= 20.0 and z == pytest.approx(2.0, abs=0.05)


def test_contact_parameters_match_the_authors_ant():
    """Defaults of the HRL2E authors' ant.xml (qin-you/HRL2E 8bc8424, environments/assets/ant.xml) on
    every geom; with the AntPush block every geom gets solimp (0.995, 0.995, 0.01) (maze_env.py)."""
    for name, solimp in (("AntMaze", [0.8, 0.8, 0.01]), ("AntMazeHRL2E", [0.8, 0.8, 0.01]), ("AntPush", [0.995, 0.995, 0.01]),
                         ("AntFall", [0.995, 0.995, 0.01])):
        model = make(name).unwrapped.model
        np.testing.assert_allclose(model.geom_solimp[:, :3], np.tile(solimp, (model.ngeom, 1)))
        np.testing.assert_allclose(model.geom_solref, np.tile([0.02, 1.0], (model.ngeom, 1)))
        np.testing.assert_allclose(model.geom_friction, np.tile([1.0, 0.5, 0.5], (model.ngeom, 1)))
        np.testing.assert_allclose(model.geom_margin, 0.01)
        np.testing.assert_array_equal(model.geom_condim, 3)
        ant = [k for k in range(model.ngeom) if model.geom_bodyid[k] != 0 and not model.geom(k).name.startswith("block")]
        np.testing.assert_array_equal(model.geom_contype[ant], 1)
        np.testing.assert_array_equal(model.geom_conaffinity[ant], 0)
        world = [k for k in range(model.ngeom) if model.geom_bodyid[k] == 0]
        np.testing.assert_array_equal(model.geom_contype[world], 1)
        np.testing.assert_array_equal(model.geom_conaffinity[world], 1)
        np.testing.assert_allclose(model.dof_armature[6:14], 1.0)
        np.testing.assert_allclose(model.dof_damping[6:14], 1.0)


def test_block_as_the_authors_built_it():
    model = make("AntPush").unwrapped.model
    body = model.body("block_2_2")
    geom = model.geom("block_2_2_geom")
    assert body.mass[0] == pytest.approx(0.0002)
    np.testing.assert_allclose(geom.size, [4.0, 4.0, 2.0])  # a full 8 x 8 cell, 4 high
    assert body.pos[2] - geom.size[2] == pytest.approx(0.0)  # resting on the floor
    for axis in ("x", "y"):
        joint = model.joint(f"block_2_2_{axis}")
        assert joint.type[0] == mujoco.mjtJoint.mjJNT_SLIDE
        assert model.dof_damping[joint.dofadr[0]] == 0.0 and model.dof_armature[joint.dofadr[0]] == 0.0
    assert geom.contype[0] == 1 and geom.conaffinity[0] == 1


def _set_block(env, joints):
    """Put the block's slide joints (x, y on AntPush; y, z on AntFall) at ``joints``, nothing else moved."""
    unwrapped = env.unwrapped
    qpos = unwrapped.data.qpos.copy()
    qpos[15:] = joints
    unwrapped.set_state(qpos, unwrapped.data.qvel.copy())


def test_info_says_where_the_block_is_from_its_start_and_whether_it_left_its_cell():
    env = make("AntPush")
    _, info = env.reset(seed=0)
    unwrapped = env.unwrapped
    np.testing.assert_array_equal(unwrapped.block_start, [0.0, 8.0, 2.0])
    np.testing.assert_array_equal(info["block_displacement"], [0.0, 0.0, 0.0])
    assert info["block_left_cell"] is False
    obs = unwrapped._get_obs()
    _set_block(env, [8.0, 0.0])  # into the free cell (2, 3)
    np.testing.assert_array_equal(unwrapped._get_obs(), obs)  # the block is not observed
    _, _, _, _, info = env.step(ZERO_ACTION)
    np.testing.assert_allclose(info["block_displacement"], [8.0, 0.0, 0.0], atol=0.05)
    assert info["block_left_cell"] is True
    mujoco.mj_kinematics(unwrapped.model, unwrapped.data)
    np.testing.assert_allclose(unwrapped.data.xpos[_block(env)], unwrapped.block_start + unwrapped.block_displacement())
    for joints, left in (([3.5, 0.0], False), ([4.5, 0.0], True), ([0.0, -3.5], False), ([-4.5, 0.0], True)):
        env.reset(seed=0)
        _set_block(env, joints)  # half a cell (4) is the cell's edge
        assert env.step(ZERO_ACTION)[-1]["block_left_cell"] is left


def test_antfall_info_has_its_block_in_y_and_z():
    env = make("AntFall")
    env.reset(seed=0)
    np.testing.assert_array_equal(env.unwrapped.block_start, [8.0, 8.0, PLATFORM_HEIGHT + 2.0])
    _set_block(env, [8.0, -3.0])  # over the chasm, on its way down
    _, _, _, _, info = env.step(ZERO_ACTION)
    assert info["block_displacement"][0] == 0.0 and info["block_displacement"][1] == pytest.approx(8.0, abs=0.05)
    assert info["block_displacement"][2] < -3.0 and info["block_left_cell"] is True


def test_a_task_without_a_block_has_no_block_in_its_info():
    env = make("AntMaze")
    _, info = env.reset(seed=0)
    assert env.unwrapped.block_start is None
    assert not any(key.startswith("block") for key in {**info, **env.step(ZERO_ACTION)[-1]})
    with pytest.raises(ValueError, match="AntMazeEnv has no movable block"):
        env.unwrapped.block_displacement()


def test_a_maze_with_two_blocks_is_refused():
    class TwoBlocks(envs.AntPushEnv):
        MAZE_MAP = [[1, 1, 1, 1], [1, "r", "M", 1], [1, "M", 0, 1], [1, 1, 1, 1]]

    with pytest.raises(ValueError, match=r"describes one block; the maze has 2, at \[\(1, 2\), \(2, 1\)\]"):
        TwoBlocks()


def _ray_distance(name, start_cell, direction):
    """Distance from the centre of ``start_cell`` (1 unit above the floor) to the first wall along
    ``direction`` (x, y), from ``mujoco.mj_ray`` against the static geoms only."""
    env = make(name)
    env.reset(seed=0)
    unwrapped = env.unwrapped
    x, y = unwrapped.cell_xy(*start_cell)
    geomid = np.zeros(1, dtype=np.int32)
    vec = np.array([*direction, 0.0], dtype=np.float64)
    distance = mujoco.mj_ray(unwrapped.model, unwrapped.data, np.array([x, y, 1.0]), vec, None, 1, -1, geomid)
    return distance, unwrapped.model.geom(int(geomid[0])).name


def test_ray_casts_tell_the_two_mazes_apart():
    # From cell (1, 2) straight down the rows (+y): HIRO's U wall is in the next cell, the authors'
    # maze is open down to the outer wall (4, 2).
    assert _ray_distance("AntMaze", (1, 2), (0.0, 1.0)) == pytest.approx((4.0, "wall_2_2"))
    assert _ray_distance("AntMazeHRL2E", (1, 2), (0.0, 1.0)) == pytest.approx((20.0, "wall_4_2"))
    # From the start (+y) both mazes have the wall cell (2, 1).
    for name in ("AntMaze", "AntMazeHRL2E"):
        assert _ray_distance(name, (1, 1), (0.0, 1.0)) == pytest.approx((4.0, "wall_2_1"))


# ----- AntFall: the platform, the chasm, the falling block and the 3-D target -----

# The authors' AntFall (qin-you/HRL2E 8bc8424, environments/maze_env.py): rows 0-5 at y = -8 .. 32,
# columns 0-3 at x = -8 .. 16; row 3 (y in [12, 20]) is the chasm in columns 1 and 2.
CHASM_CELLS = [(3, 1), (3, 2)]
FALL_BLOCK = "block_2_2"


def _fall_block_qpos(env):
    """The AntFall block's (y, z) joint values."""
    model, data = env.unwrapped.model, env.unwrapped.data
    return np.array([data.qpos[model.joint(f"{FALL_BLOCK}_{axis}").qposadr[0]] for axis in "yz"])


def _ray(env, start, direction):
    """Distance and geom name of the first geom hit from ``start`` along ``direction`` (ant excluded)."""
    unwrapped = env.unwrapped
    geomid = np.zeros(1, dtype=np.int32)
    torso = unwrapped.model.body("torso").id
    distance = mujoco.mj_ray(unwrapped.model, unwrapped.data, np.asarray(start, dtype=np.float64),
                             np.asarray(direction, dtype=np.float64), None, 1, torso, geomid)
    return distance, unwrapped.model.geom(int(geomid[0])).name


def test_antfall_platform_everywhere_but_the_chasm():
    model = make("AntFall").unwrapped.model
    platforms = {model.geom(k).name for k in range(model.ngeom) if model.geom(k).name.startswith("platform_")}
    assert platforms == {f"platform_{i}_{j}" for i in range(6) for j in range(4) if (i, j) not in CHASM_CELLS}
    geom = model.geom("platform_4_1")  # cell (4, 1): x = 0, y = 24
    np.testing.assert_allclose(geom.pos, [0.0, 24.0, 2.0])
    np.testing.assert_allclose(geom.size, [4.0, 4.0, 2.0])
    assert model.body("torso").pos[2] == pytest.approx(0.75 + PLATFORM_HEIGHT)


def test_antfall_ray_casts_find_the_chasm_and_the_platform_edge():
    env = make("AntFall")
    env.reset(seed=0)
    # Straight down from z = 10: over the chasm the ray reaches the ground (z = 0), over the far
    # side's platform it stops on its top (z = 4).
    assert _ray(env, [0.0, 16.0, 10.0], [0, 0, -1]) == pytest.approx((10.0, "floor"))
    assert _ray(env, [0.0, 24.0, 10.0], [0, 0, -1]) == pytest.approx((6.0, "platform_4_1"))
    # Inside the chasm, 2 above its floor: the platform's edges are 4 away on both sides (y = 12,
    # y = 20), and along +x the chasm spans both columns up to the platform under wall (3, 3) at x = 12.
    assert _ray(env, [0.0, 16.0, 2.0], [0, -1, 0]) == pytest.approx((4.0, "platform_2_1"))
    assert _ray(env, [0.0, 16.0, 2.0], [0, 1, 0]) == pytest.approx((4.0, "platform_4_1"))
    assert _ray(env, [0.0, 16.0, 2.0], [1, 0, 0]) == pytest.approx((12.0, "platform_3_3"))
    # The block stands on the platform 4 high, its top at 8: seen from above the start row at z = 10.
    assert _ray(env, [8.0, 8.0, 10.0], [0, 0, -1]) == pytest.approx((2.0, f"{FALL_BLOCK}_geom"), abs=0.05)


def test_antfall_block_as_the_authors_built_it():
    model = make("AntFall").unwrapped.model
    body, geom = model.body(FALL_BLOCK), model.geom(f"{FALL_BLOCK}_geom")
    assert body.mass[0] == pytest.approx(0.001)
    np.testing.assert_allclose(geom.size, [0.99 * 4.0, 0.99 * 4.0, 2.0])
    np.testing.assert_allclose(body.pos, [8.0, 8.0, PLATFORM_HEIGHT + 2.0])  # resting on the platform
    assert f"{FALL_BLOCK}_x" not in {model.joint(k).name for k in range(model.njnt)}
    for axis, limits in (("y", [-8.0, 8.0]), ("z", [-4.0, 0.0])):
        joint = model.joint(f"{FALL_BLOCK}_{axis}")
        assert joint.type[0] == mujoco.mjtJoint.mjJNT_SLIDE
        assert model.jnt_limited[joint.id] and model.jnt_margin[joint.id] == pytest.approx(0.01)
        np.testing.assert_allclose(model.jnt_range[joint.id], limits)
        assert model.dof_damping[joint.dofadr[0]] == 0.0 and model.dof_armature[joint.dofadr[0]] == 0.0


def test_the_ant_pushes_the_antfall_block_into_the_chasm():
    """A scripted push: the ant, behind the block, is driven at 2 units/s in +y until the block is
    at its joint limit over the chasm, then backs off (at 1 unit/s for 10 steps): the block drops
    to the chasm's floor, its top flush with the platform (a bridge), and the ant stays up."""
    env = make("AntFall", max_episode_steps=10_000)
    unwrapped = env.unwrapped
    env.reset(seed=0)
    teleport(env, [8.0, 8.0 - 3.96 - 0.6])  # block centred at (8, 8), back face at y = 4.04

    def drive(speed):
        qvel = unwrapped.data.qvel.copy()
        qvel[:2] = [0.0, speed]
        unwrapped.set_state(unwrapped.data.qpos.copy(), qvel)
        env.step(ZERO_ACTION)

    for _ in range(100):
        if unwrapped.data.qpos[1] >= 16.0 - 3.96 - 0.6:  # the block's back face at its limit y = 12.04
            break
        drive(2.0)
    assert _fall_block_qpos(env)[0] == pytest.approx(8.0, abs=0.1)
    for _ in range(10):
        drive(-1.0)
    heights = []
    for _ in range(50):
        env.step(ZERO_ACTION)
        heights.append(unwrapped.data.xpos[unwrapped.model.body(FALL_BLOCK).id, 2])
    assert heights[-1] < PLATFORM_HEIGHT  # its centre below the platform's top: it fell
    assert heights[-1] == pytest.approx(2.0, abs=0.05)  # on the floor; its top at z = 4, level with the platform
    assert unwrapped.data.qpos[2] > PLATFORM_HEIGHT  # the ant did not follow it


def _gait(t):
    """A fixed periodic gait: hips and ankles in phase-shifted sines at half the torque range."""
    return (15.0 * np.sin(0.5 * t + np.arange(8) * np.pi / 4)).astype(np.float32)


@pytest.mark.parametrize("bridged", [True, False])
def test_the_ant_walks_on_the_bridge_and_falls_without_it(bridged):
    """Teleported over the chasm's column 2 at (8, 16), the ant stays above the platform height
    for 50 steps of a fixed gait when the block has dropped there (y + 8, z - 4), and falls to the
    chasm's floor when the block is still in its cell."""
    env = make("AntFall", max_episode_steps=10_000)
    env.reset(seed=0)
    teleport(env, [8.0, 16.0], block_qpos=[8.0, -4.0] if bridged else [0.0, 0.0])
    heights = []
    for t in range(50):
        obs, *_ = env.step(_gait(t))
        heights.append(obs[2])
    if bridged:
        assert min(heights) > PLATFORM_HEIGHT
        assert _ray(env, [8.0, 16.0, 10.0], [0, 0, -1]) == pytest.approx((6.0, f"{FALL_BLOCK}_geom"), abs=0.05)
    else:
        assert heights[-1] < 1.0


def test_antfall_distance_is_three_dimensional():
    """At the target's (x, y) on the far platform the ant succeeds; in the chasm at (0, 16) it is
    11 away in the plane but ~4 lower: reward = -||(x, y, z) - (0, 27, 4.5)||, not the planar distance."""
    env = make("AntFall")
    unwrapped = env.unwrapped
    env.reset(seed=0)
    _, reward, terminated, _, info = teleport(env, [0.0, 27.0])
    z = info["z_position"]
    assert z > PLATFORM_HEIGHT and info["is_success"] and terminated
    assert reward == pytest.approx(-abs(z - 4.5), abs=1e-6)
    env.reset(seed=0)
    teleport(env, [0.0, 16.0])
    for _ in range(30):
        _, reward, terminated, _, info = env.step(ZERO_ACTION)
    x, y, z = unwrapped.data.qpos[:3]
    assert z < 1.0  # on the chasm's floor
    assert reward == pytest.approx(-np.sqrt(x**2 + (y - 27.0) ** 2 + (z - 4.5) ** 2), abs=1e-6)
    assert -reward - np.hypot(x, y - 27.0) > 0.5
    assert not info["is_success"] and not terminated


def test_random_steps_keep_antfall_finite_and_the_block_in_its_range():
    env = make("AntFall", max_episode_steps=10_000)
    env.action_space.seed(0)
    env.reset(seed=0)
    for _ in range(10_000):
        obs, reward, *_ = env.step(env.action_space.sample())
        assert np.isfinite(obs).all() and np.isfinite(reward) and np.isfinite(env.unwrapped.data.qpos).all()
    y, z = _fall_block_qpos(env)
    # the joint limits (soft); on the platform the block rests 0.02 high, on the two geoms' 0.01 margins
    assert -8.1 <= y <= 8.1 and -4.1 <= z <= 0.05


@pytest.mark.parametrize("name", list(EXPECTED))
def test_gymnasium_check_env(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gym_check_env(make(name).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("name", list(EXPECTED))
def test_sb3_check_env(name):
    sb3_check_env(make(name), warn=False)


@pytest.mark.parametrize("name", list(EXPECTED))
def test_rgb_array_render(name):
    env = make(name, render_mode="rgb_array", width=96, height=64)
    env.reset(seed=0)
    frame = env.render()
    env.close()
    assert frame.shape == (64, 96, 3)
    assert frame.dtype == np.uint8
    assert frame.std() > 1.0
