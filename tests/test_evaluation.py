"""The three evaluation protocols (hiro, hrl2e, authors-replan) on scripted episodes where they disagree."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HRL2E
from sb3_hrl2e.common.evaluation import PROTOCOLS, evaluate_success, evaluate_success_batched, make_evaluation_env
from tests.toy_env import PointEnv


class SuccessAtStepThree(gym.Env):
    """obs (t,); 10-step episodes that never end on success; success only at step 3, and only for a
    positive action. An agent passing by the target at step 3 and leaving it."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        self.t += 1
        success = self.t == 3 and float(action[0]) > 0
        return np.array([self.t], np.float32), -1.0, False, self.t >= 10, {"is_success": success}


class ScriptedAgent:
    """``predict`` always acts +1 (the trained hierarchy passes by the target); the per-step replanning
    policy always acts -1 (it never gets there)."""

    class policy:  # noqa: N801 - stands in for HRL2EPolicy
        @staticmethod
        def set_training_mode(mode):
            pass

        @staticmethod
        def obs_to_tensor(obs):
            return th.as_tensor(obs), True

        @staticmethod
        def replan_action(obs):
            return -th.ones(obs.shape[0], 1)

        @staticmethod
        def unscale_action(action):
            return action

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.ones((1, 1), np.float32), state


@pytest.mark.parametrize(
    "protocol,success,length",
    [("hiro", False, 10), ("hrl2e", True, 3), ("authors-replan", False, 10)],
)
def test_protocols_disagree_on_a_scripted_episode(protocol, success, length):
    result = evaluate_success(ScriptedAgent(), SuccessAtStepThree(), n_episodes=2, protocol=protocol)
    assert result.successes == [success, success] and result.lengths == [length, length]
    assert result.success_rate == float(success) and result.protocol == protocol
    assert result.mean_return == -length


def test_unknown_protocol_names_the_accepted_ones():
    with pytest.raises(ValueError, match=r"unknown evaluation protocol 'paper': expected one of \['authors-replan', 'hiro', 'hrl2e'\]"):
        evaluate_success(ScriptedAgent(), SuccessAtStepThree(), protocol="paper")


@pytest.mark.parametrize(
    "env_id,protocol,horizon,terminates",
    [
        ("AntMaze", "hiro", 500, False),
        ("AntMazeHRL2E", "hrl2e", 1500, True),
        ("AntPush", "hrl2e", 1000, True),
        ("AntPush", "authors-replan", 1000, True),
    ],
)
def test_evaluation_env_follows_the_protocol(env_id, protocol, horizon, terminates):
    env = make_evaluation_env(env_id, protocol)
    assert env.spec.max_episode_steps == horizon
    assert env.unwrapped.terminate_on_success is terminates
    assert set(PROTOCOLS) == {"hiro", "hrl2e", "authors-replan"}


def test_replan_action_is_target_goal_gate_argmax_member_action():
    model = HRL2E(PointEnv(), n_low_level_policies=3, gate_input="position", policy_kwargs=dict(net_arch=[16]), seed=0)
    policy = model.policy
    obs = th.randn(5, 3)
    with th.no_grad():
        actions = policy.replan_action(obs)
        goal = policy.high_level.actor_target(obs)[0] * policy.goal_scale
        scores = policy.gates(th.cat([obs[:, :2], goal], dim=-1))  # (K, n), Eq. 13
        expected = [policy.low_level.actor(th.cat([obs[i : i + 1], goal[i : i + 1]], dim=-1))[int(scores[:, i].argmax()), 0] for i in range(5)]
    th.testing.assert_close(actions, th.stack(expected))


def test_authors_replan_needs_an_hrl2e_policy():
    class Flat:
        policy = object()

    with pytest.raises(ValueError, match="'authors-replan' protocol needs an HRL2E or HIRO agent"):
        evaluate_success(Flat(), SuccessAtStepThree(), n_episodes=1, protocol="authors-replan")


@pytest.mark.parametrize("protocol", ["hrl2e", "hiro", "authors-replan"])
def test_batched_evaluation_plays_the_same_episodes_as_one_at_a_time(protocol):
    model = HRL2E(PointEnv(), n_low_level_policies=2, learning_starts=50, policy_kwargs=dict(net_arch=[16]), seed=0, device="cpu")
    model.learn(300)
    one = evaluate_success(model, PointEnv(target=(1.0, 0.0)), n_episodes=6, seed=3, protocol=protocol)
    batched = evaluate_success_batched(model, [PointEnv(target=(1.0, 0.0)) for _ in range(6)], seed=3, protocol=protocol)
    assert batched.lengths == one.lengths and batched.successes == one.successes
    np.testing.assert_allclose(batched.returns, one.returns, rtol=1e-5)  # float32 batches may round differently
    np.testing.assert_allclose(batched.closest_distances, one.closest_distances, rtol=1e-5)


class Still:
    """Zero torques for every episode of the batch: the ant stays near its start."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros((len(obs), 8), np.float32), state


def test_closest_distance_is_the_minimum_over_the_episode_reset_included():
    env = make_evaluation_env("AntMaze", "hrl2e", max_episode_steps=5)
    result = evaluate_success(Still(), env, n_episodes=2, seed=0)
    assert len(result.closest_distances) == 2
    assert all(15.5 < d <= 16.2 for d in result.closest_distances)  # (0, 0) +- reset noise, target (0, 16)
    assert result.mean_closest_distance == pytest.approx(np.mean(result.closest_distances))


class BlockPushedAtReset(gym.Wrapper):
    """AntPush with its block's (x, y) joints set to ``joints`` right after each reset, as if pushed there."""

    def __init__(self, env, joints):
        super().__init__(env)
        self.joints = joints

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        task = self.env.unwrapped
        qpos = task.data.qpos.copy()
        qpos[15:17] = self.joints
        task.set_state(qpos, task.data.qvel.copy())
        return obs, info


def _antpush(joints=None):
    env = make_evaluation_env("AntPush", "hrl2e", max_episode_steps=3)
    return env if joints is None else BlockPushedAtReset(env, joints)


def test_the_block_is_recorded_where_it_ends_and_whether_it_left_its_cell():
    pushed = evaluate_success(Still(), _antpush((8.0, 0.0)), n_episodes=2)  # into the free cell (2, 3)
    np.testing.assert_allclose(pushed.block_distances, [8.0, 8.0], atol=0.05)
    assert pushed.block_moved == [True, True] and pushed.block_moved_share == 1.0
    assert pushed.mean_block_distance == pytest.approx(8.0, abs=0.05)
    still = evaluate_success(Still(), _antpush(), n_episodes=2)
    # untouched, the block settles 0.02 off in x and y (the contact margins of the wall corners it touches)
    np.testing.assert_allclose(still.block_distances, [0.0, 0.0], atol=0.05)
    assert still.block_moved == [False, False] and still.block_moved_share == 0.0
    batched = evaluate_success_batched(Still(), [_antpush((-3.0, 0.0)), _antpush((-8.0, 0.0))])
    np.testing.assert_allclose(batched.block_distances, [3.0, 8.0], atol=0.05)
    assert batched.block_moved == [False, True]


def test_the_block_displacements_say_which_way_it_went():
    aside = evaluate_success(Still(), _antpush((8.0, 0.0)), n_episodes=2)  # into the side cell (2, 3)
    np.testing.assert_allclose(aside.block_displacements, [(8.0, 0.0), (8.0, 0.0)], atol=0.05)
    ahead = evaluate_success_batched(Still(), [_antpush((0.0, 8.0)), _antpush((-5.0, 0.0))])  # into the target's corridor
    np.testing.assert_allclose(ahead.block_displacements, [(0.0, 8.0), (-5.0, 0.0)], atol=0.05)
    assert ahead.block_moved == [True, True]
    np.testing.assert_allclose(ahead.block_distances, np.linalg.norm(ahead.block_displacements, axis=1), atol=0.01)


def test_a_task_without_a_block_records_none():
    result = evaluate_success(Still(), make_evaluation_env("AntMaze", "hrl2e", max_episode_steps=3), n_episodes=1)
    assert result.block_distances == [] and result.block_moved == [] and result.block_displacements == []
    assert np.isnan(result.mean_block_distance) and np.isnan(result.block_moved_share)
