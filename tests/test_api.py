"""The user-facing API: ways to pass an env, keyword construction, and clear errors on bad input."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

import envs  # noqa: F401  registers hrl2e/AntMaze-v0, hrl2e/AntPush-v0, hrl2e/AntFall-v0
from sb3_hrl2e import HIRO, HRL2E, Gates, HighLevelTD3, LowLevelEnsemble
from sb3_hrl2e.common.wrappers import GoalConditionedAntWrapper
from tests.toy_env import PointEnv

SMALL = dict(policy_kwargs=dict(net_arch=[8]), buffer_size=1000, batch_size=10)


@pytest.mark.parametrize("env", ["AntMaze", "hrl2e/AntPush-v0"])
def test_env_by_name(env):
    model = HRL2E(env, **SMALL)
    assert model.observation_space.shape == (30,) and model.action_space.shape == (8,)
    assert model.goal_indices == [0, 1] and model.goal_bound == [10.0, 10.0]


@pytest.mark.parametrize("wrapped", [True, False])
def test_antfall_gives_a_three_dimensional_goal_spec(wrapped):
    """Through the wrapper or straight from the unwrapped env's ``subgoal_bound`` (a tuple there; a
    number on the planar tasks, which still works)."""
    env = "AntFall" if wrapped else DummyVecEnv([lambda: gym.make("hrl2e/AntFall-v0")])
    model = HRL2E(env, **SMALL)
    assert model.goal_indices == [0, 1, 2] and model.goal_bound == [10.0, 10.0, 0.5]
    np.testing.assert_allclose(model.policy.goal_scale.numpy(), [10.0, 10.0, 0.5])
    planar = DummyVecEnv([lambda: gym.make("hrl2e/AntMaze-v0")])
    assert HIRO(planar, **SMALL).goal_bound == [10.0, 10.0]


def test_env_as_gym_env_vecenv_and_keywords():
    assert HRL2E(PointEnv(), **SMALL).state_dim == 3
    venv = DummyVecEnv([lambda: GoalConditionedAntWrapper(PointEnv())])
    assert HRL2E(env=venv, policy="MlpPolicy", **SMALL).goal_bound == [2.0, 2.0]
    raw_venv = DummyVecEnv([PointEnv])  # unwrapped, but it exposes goal_indices and subgoal_bound
    assert HRL2E(env=raw_venv, policy="MlpPolicy", **SMALL).goal_indices == [0, 1]


def test_hiro_is_hrl2e_with_one_member_and_no_gates():
    model = HIRO(PointEnv(), **SMALL)
    assert isinstance(model, HRL2E) and model.n_low_level_policies == 1 and model.policy.gates is None
    assert isinstance(model.policy.low_level, LowLevelEnsemble) and model.policy.low_level.n_members == 1


def test_policy_holds_the_three_boxes_of_fig1():
    """HRL2E paper Fig. 1: a high-level TD3, K low-level members and the Gates."""
    policy = HRL2E(PointEnv(), n_low_level_policies=3, **SMALL).policy
    assert isinstance(policy.high_level, HighLevelTD3)
    assert isinstance(policy.low_level, LowLevelEnsemble) and policy.low_level.n_members == 3
    assert isinstance(policy.gates, Gates) and policy.gates.n_members == 3
    assert policy.low_level.actor.optimizer is not policy.low_level.critic.optimizer
    names = {name.split(".")[0] for name, _ in policy.named_parameters()}
    assert names == {"high_level", "low_level", "gates"}


def test_policy_name_in_place_of_env():
    with pytest.raises(ValueError, match=r"takes the environment first: HRL2E\(env, policy='MlpPolicy'\)"):
        HRL2E("MlpPolicy")


def test_unknown_env_name_lists_known_names():
    with pytest.raises(ValueError, match="AntMaze"):
        HRL2E("AntLabyrinth")


class _ActionSpaceEnv(PointEnv):
    def __init__(self, action_space):
        super().__init__()
        self.action_space = action_space


@pytest.mark.parametrize("space", [gym.spaces.Discrete(3), gym.spaces.MultiDiscrete([2, 3])])
def test_discrete_actions_are_rejected(space):
    with pytest.raises(ValueError, match="Box"):
        HRL2E(_ActionSpaceEnv(space))


def test_observation_without_torso_position_is_rejected():
    with pytest.raises(ValueError, match="torso"):
        HRL2E(gym.make("Pendulum-v1"))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(n_low_level_policies=0), "n_low_level_policies must be an integer >= 1"),
        (dict(c=0), "c must be an integer >= 1"),
        (dict(n_low_level_policies=3, correction_policy_index=3), r"correction_policy_index must be in .* = \[0, 2\], got 3"),
        (dict(low_level_exploration_noise=-0.1), "low_level_exploration_noise must be a finite number >= 0"),
        (dict(high_level_target_policy_noise=float("nan")), "high_level_target_policy_noise"),
        (dict(batch_size=2000, buffer_size=1000), r"batch_size \(2000\) must not exceed buffer_size \(1000\)"),
        (dict(ensemble_target="mean"), "ensemble_target must be one of"),
        (dict(gate_input="image"), "gate_input must be one of"),
        (dict(learning_rate=-1e-3), r"learning_rate must be a finite number > 0 or a schedule \(callable\), got -0.001"),
        (dict(tau=1.5), r"tau must be a number in \[0, 1\], got 1.5"),
        (dict(learning_starts=-1), "learning_starts must be an integer >= 0, got -1"),
        (dict(gate_epsilon=2.0), r"gate_epsilon must be a number in \[0, 1\], got 2.0"),
        (dict(n_correction_candidates=1), "n_correction_candidates must be an integer >= 2, got 1"),
    ],
)
def test_bad_hyperparameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        HRL2E(PointEnv(), **{**SMALL, **kwargs})


def test_vecenv_with_several_envs_is_rejected():
    venv = DummyVecEnv([lambda: GoalConditionedAntWrapper(PointEnv())] * 2)
    with pytest.raises(ValueError):
        HRL2E(venv, **SMALL)


def test_predict_carries_hierarchy_state_and_resets_on_episode_start():
    model = HRL2E(PointEnv(), c=5, **SMALL)
    obs = np.zeros((1, 3), dtype=np.float32)
    _, state = model.predict(obs, episode_start=np.ones(1, dtype=bool), deterministic=True)
    assert state.steps_left[0] == 4
    _, state2 = model.predict(obs + 0.5, state=state, episode_start=np.zeros(1, dtype=bool), deterministic=True)
    assert state2.steps_left[0] == 3
    np.testing.assert_allclose(state2.goal, state.goal - 0.5, atol=1e-6)  # Eq. 5 with f moved by +0.5
    _, state3 = model.predict(obs, state=state2, episode_start=np.ones(1, dtype=bool), deterministic=True)
    assert state3.steps_left[0] == 4
    np.testing.assert_allclose(state3.goal, state.goal, atol=1e-6)  # same obs, fresh goal from the actor


def test_zoo_style_vecenv_of_the_raw_task_trains_and_predicts():
    # The zoo builds a VecEnv of the registered id without our wrapper; its observations are float64.
    venv = DummyVecEnv([lambda: gym.make("hrl2e/AntMaze-v0")])
    model = HRL2E(venv, learning_starts=50, **SMALL)
    model.learn(120)
    obs = venv.reset()
    assert obs.dtype == np.float64
    action, state = model.predict(obs, episode_start=np.ones(1, dtype=bool), deterministic=True)
    assert action.shape == (1, 8) and np.abs(action).max() <= 30 and state.steps_left[0] == model.c - 1


def test_target_networks_stay_in_eval_mode():
    model = HRL2E(PointEnv(), learning_starts=20, **SMALL)
    model.learn(40)
    policy = model.policy
    policy.set_training_mode(True)
    assert policy.low_level.critic.training and policy.gates.training
    assert not any(net.training for net in (policy.low_level.actor_target, policy.low_level.critic_target,
                                            policy.high_level.actor_target, policy.high_level.critic_target))
