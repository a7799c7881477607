"""The HIRO ant tasks: registration, geometry, reward, the AntPush block, checkers, rendering."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs

ZERO_ACTION = np.zeros(8, dtype=np.float32)

# Hand-copied from HIRO's code (tensorflow/models research/efficient-hrl: environments/maze_env_utils.py
# construct_maze, targets from context/configs/ant_maze.gin and ant_push_single.gin) so that a wrong
# layout in envs/ fails these tests.
EXPECTED = {
    "AntMaze": {
        "walls": ["11111", "1...1", "111.1", "1...1", "11111"],
        "start": (1, 1),
        "target": (0.0, 16.0),
        "nq": 15,
    },
    "AntPush": {
        "walls": ["11111", "1..11", "1...1", "11.11", "11111"],
        "start": (1, 2),
        "target": (0.0, 19.0),
        "nq": 17,
    },
}


def make(name, **kwargs):
    """gymnasium.make through the short-name resolver."""
    return gymnasium.make(envs.resolve_env_id(name), **kwargs)


def teleport(env, xy):
    """Put the ant's torso at ``xy`` at rest, then take one zero-action step."""
    unwrapped = env.unwrapped
    qpos = unwrapped.init_qpos.copy()
    qpos[:2] = xy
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
        envs.resolve_env_id("AntFall")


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


@pytest.mark.parametrize("name,steps", [("AntMaze", 1500), ("AntPush", 1000)])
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
                np.testing.assert_allclose(geom.pos, [8 * (j - j0), 8 * (i - i0), 2.0])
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
    assert unwrapped.goal_indices == (0, 1)
    assert unwrapped.subgoal_bound == 10.0
    env.reset(seed=0)
    _, reward, terminated, _, info = teleport(env, unwrapped.target)
    assert info["is_success"] and terminated
    assert reward == pytest.approx(0.0, abs=0.1)
    assert reward == pytest.approx(-info["distance"])


@pytest.mark.parametrize("name,cell", [("AntMaze", (1, 3)), ("AntPush", (2, 1))])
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
    assert path[-1, 1] == pytest.approx(8.0)


def test_block_stops_at_the_wall_face():
    env = make("AntPush")
    env.reset(seed=0)
    path = _push_block(env, [-20.0, 0.0], steps=200)
    # Wall (2, 0) has its face at x = -12; the block's half width is 0.98 * 4.
    face_stop = -12.0 + 0.98 * 4.0
    assert path[-1, 0] == pytest.approx(face_stop, abs=0.1)
    assert path[:, 0].min() > face_stop - 0.3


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
