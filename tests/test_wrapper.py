"""GoalConditionedAntWrapper and the goal functions (Eq. 5, 8, 14), numpy and torch."""

import warnings

import gymnasium
import numpy as np
import pytest
import torch
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from sb3_hrl2e.common import goals
from sb3_hrl2e.common.wrappers import GoalConditionedAntWrapper, make_goal_conditioned_env, subgoal_bounds

# Hand-computed: f(s) + g - f(s') = (1, 2) + (3, -1) - (0, 5) = (4, -4); ||(4, -4)|| = sqrt(32).
POS, GOAL, NEXT = [1.0, 2.0], [3.0, -1.0], [0.0, 5.0]
TRANSITION = [4.0, -4.0]
DISTANCE = 32.0**0.5
# A second row: (0, 0) + (3, 4) - (0, 0) = (3, 4), distance 5.
BATCH = ([POS, [0.0, 0.0]], [GOAL, [3.0, 4.0]], [NEXT, [0.0, 0.0]])
BATCH_TRANSITION = [TRANSITION, [3.0, 4.0]]
BATCH_DISTANCE = [DISTANCE, 5.0]

ARRAY_TYPES = {
    "numpy": lambda x: np.asarray(x, dtype=np.float64),
    "torch": lambda x: torch.tensor(x, dtype=torch.float64),
}


def as_numpy(x):
    """Convert a numpy array or torch tensor to numpy."""
    return x.numpy() if isinstance(x, torch.Tensor) else np.asarray(x)


@pytest.mark.parametrize("kind", list(ARRAY_TYPES))
def test_goal_transition_eq5(kind):
    cast = ARRAY_TYPES[kind]
    out = goals.goal_transition(cast(POS), cast(GOAL), cast(NEXT))
    assert type(out) is type(cast(POS))
    np.testing.assert_allclose(as_numpy(out), TRANSITION)
    out = goals.goal_transition(*map(cast, BATCH))
    np.testing.assert_allclose(as_numpy(out), BATCH_TRANSITION)


@pytest.mark.parametrize("kind", list(ARRAY_TYPES))
@pytest.mark.parametrize("fn", [goals.intrinsic_reward, goals.gate_score], ids=["eq8", "eq14"])
def test_negative_distance_eq8_eq14(kind, fn):
    cast = ARRAY_TYPES[kind]
    out = fn(cast(POS), cast(GOAL), cast(NEXT))
    assert as_numpy(out).shape == ()
    assert float(out) == pytest.approx(-DISTANCE)
    out = fn(*map(cast, BATCH))
    assert as_numpy(out).shape == (2,)
    np.testing.assert_allclose(as_numpy(out), -np.array(BATCH_DISTANCE))


def test_goal_functions_broadcast_a_shared_goal():
    positions = np.zeros((3, 4, 2))
    out = goals.intrinsic_reward(positions, np.array([3.0, 4.0]), positions)
    np.testing.assert_allclose(out, -5.0 * np.ones((3, 4)))


@pytest.mark.parametrize("name", ["AntMaze", "AntPush"])
def test_wrapper_over_hiro_tasks(name):
    env = make_goal_conditioned_env(name)
    assert env.state_dim == 30 and env.desired_goal_dim == 0
    assert env.goal_indices == (0, 1) and env.goal_dim == 2
    assert env.observation_space == spaces.Box(-np.inf, np.inf, (30,), np.float32)
    assert env.goal_space == spaces.Box(-10.0, 10.0, (2,), np.float32)
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == (30,)
    np.testing.assert_allclose(env.goal_mapping(env.state(obs)), env.unwrapped.data.qpos[:2], atol=1e-6)
    _, reward, _, _, info = env.step(env.action_space.sample())
    assert reward == pytest.approx(-info["distance"]) and "is_success" in info
    assert make_goal_conditioned_env(env) is env


def test_wrapper_over_antfall_has_a_three_dimensional_goal_space():
    env = make_goal_conditioned_env("AntFall")
    assert env.goal_indices == (0, 1, 2) and env.goal_dim == 3 and env.desired_goal_dim == 0
    assert env.goal_space == spaces.Box(np.array([-10, -10, -0.5], np.float32), np.array([10, 10, 0.5], np.float32))
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(env.goal_mapping(env.state(obs)), env.unwrapped.data.qpos[:3], atol=1e-6)
    # Hand-computed, Eq. 5 and 8 in (x, y, z): (1, 2, 4.6) + (3, -1, 0.4) - (0, 5, 4.0) = (4, -4, 1), norm sqrt(33).
    state, next_state = np.zeros(30), np.zeros(30)
    state[:3], next_state[:3] = [1.0, 2.0, 4.6], [0.0, 5.0, 4.0]
    goal = np.array([3.0, -1.0, 0.4])
    np.testing.assert_allclose(env.goal_transition(state, goal, next_state), [4.0, -4.0, 1.0], atol=1e-12)
    assert env.intrinsic_reward(state, goal, next_state) == pytest.approx(-np.sqrt(33.0))


def test_subgoal_bound_is_a_number_or_one_per_goal_dimension():
    np.testing.assert_array_equal(subgoal_bounds(10.0, 2), [10.0, 10.0])
    np.testing.assert_array_equal(subgoal_bounds((10.0, 10.0, 0.5), 3), [10.0, 10.0, 0.5])
    np.testing.assert_array_equal(subgoal_bounds([4.0], 3), [4.0, 4.0, 4.0])
    assert GoalConditionedAntWrapper(gymnasium.make("hrl2e/AntFall-v0"), subgoal_bound=5.0).goal_space == spaces.Box(-5.0, 5.0, (3,), np.float32)
    with pytest.raises(ValueError, match=r"expected one number or 3 \(one per goal dimension\), got shape \(2,\)"):
        GoalConditionedAntWrapper(gymnasium.make("hrl2e/AntFall-v0"), subgoal_bound=(10.0, 10.0))
    for bad in (0.0, (10.0, -1.0), float("nan")):
        with pytest.raises(ValueError, match="every half-width must be a finite number > 0"):
            subgoal_bounds(bad, 2)


def test_gate_scores_in_three_dimensions():
    # Hand-computed: issued at (0, 0, 4.6) with g = (3, 4, 0.4), the segment ended at (3, 4, 4.0).
    position, goal, final = np.array([0.0, 0.0, 4.6]), np.array([3.0, 4.0, 0.4]), np.array([3.0, 4.0, 4.0])
    assert goals.gate_score(position, goal, final) == pytest.approx(-1.0)  # Eq. 14: -||(0, 0, 1)||
    # the authors' d cos: (3, 4, -0.6) . (3, 4, 0.4) / ||(3, 4, 0.4)|| = 24.76 / sqrt(25.16)
    assert goals.projected_displacement(position, goal, final) == pytest.approx(24.76 / np.sqrt(25.16))


@pytest.mark.parametrize(
    "env_id,state_dim,bound",
    [("AntMaze_UMaze-v5", 2 + 105, 5.0), ("PointMaze_UMaze-v3", 2 + 4, 1.25)],
)
def test_wrapper_over_gymnasium_robotics(env_id, state_dim, bound):
    env = make_goal_conditioned_env(env_id)
    assert env.state_dim == state_dim and env.desired_goal_dim == 2
    assert env.observation_space.shape == (state_dim + 2,)
    assert env.goal_space == spaces.Box(-bound, bound, (2,), np.float32)
    obs, info = env.reset(seed=0)
    np.testing.assert_allclose(obs[state_dim:], env.unwrapped.goal, atol=1e-6)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["is_success"] == info["success"]


def test_goal_functions_on_batched_states():
    env = make_goal_conditioned_env("AntMaze")
    states = torch.zeros(2, 30, dtype=torch.float64)
    next_states = torch.zeros(2, 30, dtype=torch.float64)
    states[:, :2] = torch.tensor(BATCH[0])
    next_states[:, :2] = torch.tensor(BATCH[2])
    goal = torch.tensor(BATCH[1])
    np.testing.assert_allclose(env.goal_transition(states, goal, next_states).numpy(), BATCH_TRANSITION)
    np.testing.assert_allclose(env.intrinsic_reward(states, goal, next_states).numpy(), -np.array(BATCH_DISTANCE))
    np_states = states.numpy()
    np.testing.assert_allclose(env.goal_mapping(np_states[0]), POS)


ALL_ENVS = ["AntMaze", "AntPush", "AntMaze_UMaze-v5", "PointMaze_UMaze-v3"]


class _FlatView(gymnasium.Wrapper):
    """Present the wrapper as the unwrapped env to SB3's checker.

    SB3's ``check_env`` treats any env whose ``unwrapped`` defines ``compute_reward`` (the
    gymnasium-robotics mazes) as a GoalEnv that must have a Dict observation; the flattened
    wrapper is deliberately not one, so only that detection is hidden here.
    """

    @property
    def unwrapped(self):
        return self


@pytest.mark.parametrize("env_id", ALL_ENVS)
def test_sb3_check_env_on_wrapper(env_id):
    sb3_check_env(_FlatView(make_goal_conditioned_env(env_id)), warn=False)


@pytest.mark.parametrize("env_id", ALL_ENVS)
def test_gymnasium_check_env_on_wrapper(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gym_check_env(make_goal_conditioned_env(env_id), skip_render_check=True)


class _DiscreteActionEnv(gymnasium.Env):
    """A Box-observation env with a Discrete action space."""

    observation_space = spaces.Box(-1.0, 1.0, (3,), np.float32)
    action_space = spaces.Discrete(2)


class _NoTorsoEnv(gymnasium.Env):
    """A Box env that says nothing about where the torso is."""

    observation_space = spaces.Box(-1.0, 1.0, (3,), np.float32)
    action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)


def test_discrete_action_space_is_rejected():
    with pytest.raises(ValueError, match=r"Discrete.*a Box is required"):
        GoalConditionedAntWrapper(_DiscreteActionEnv())


def test_observation_without_torso_position_is_rejected():
    with pytest.raises(ValueError, match=r"no torso position.*goal_indices"):
        GoalConditionedAntWrapper(_NoTorsoEnv())
    env = GoalConditionedAntWrapper(_NoTorsoEnv(), goal_indices=(0, 1), subgoal_bound=1.0)
    assert env.goal_dim == 2 and env.state_dim == 3


def test_tuple_observation_is_rejected():
    env = _NoTorsoEnv()
    env.observation_space = spaces.Tuple([spaces.Discrete(2)])
    with pytest.raises(ValueError, match="Box observation or a Dict"):
        GoalConditionedAntWrapper(env)


def test_unknown_env_name_through_make():
    with pytest.raises(ValueError, match=r"Unknown environment 'AntGather'.*AntMaze.*AntPush"):
        make_goal_conditioned_env("AntGather")

