"""The HRL2E authors' training protocol as constructor options (qin-you/HRL2E 8bc8424, hiro.py /
ensemble.py): warm-up goals, the Gates' warm-up and schedule, low- and high-level ``done``."""

import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HRL2E
from tests.toy_env import PointEnv

SMALL = dict(policy_kwargs=dict(net_arch=[16, 16]), seed=0, device="cpu")


def _warmup_goals(distribution, n=4000):
    model = HRL2E(PointEnv(), n_low_level_policies=2, **SMALL)
    obs = th.zeros(n, 3)
    with th.no_grad():
        _, state = model.policy.step_hierarchy(obs, None, None, random_goal=True, random_goal_distribution=distribution)
    return state.goal / model.goal_bound[0]  # normalised goals (n, 2)


def test_warmup_goals_are_uniform_or_clipped_normal():
    th.manual_seed(0)
    uniform, normal = _warmup_goals("uniform"), _warmup_goals("normal")
    assert np.abs(uniform).max() <= 1.0 and np.mean(np.abs(uniform) == 1.0) == 0.0
    assert np.mean(np.abs(uniform)) == pytest.approx(0.5, abs=0.02)
    # N(0, 1) clipped to [-1, 1]: P(|z| > 1) = 0.3173 of the entries sit on the bound
    assert np.abs(normal).max() <= 1.0
    assert np.mean(np.abs(normal) == 1.0) == pytest.approx(0.3173, abs=0.02)


def test_bad_warmup_goal_distribution_is_refused():
    with pytest.raises(ValueError, match=r"warmup_goal_distribution must be one of \('uniform', 'normal'\), got 'beta'"):
        HRL2E(PointEnv(), warmup_goal_distribution="beta", **SMALL)


def test_gates_warm_up_after_learning_starts_and_store_no_warmup_samples():
    model = HRL2E(PointEnv(max_episode_steps=1000), n_low_level_policies=3, c=5, learning_starts=30,
                  gate_learning_starts=25, batch_size=8, gate_batch_size=8, **SMALL)
    trained_at = []
    model._train_gates = lambda: trained_at.append(model.num_timesteps) or 0.0
    model.learn(30)
    assert model.gate_replay_buffer.sizes.sum() == 0  # 6 warm-up segments, none stored
    model.learn(20, reset_num_timesteps=False)
    assert model.gate_replay_buffer.sizes.sum() == 4  # the segments starting at steps 30, 35, 40 and 45
    assert not model._gates_in_use and trained_at == []  # random members, no gate updates until step 55
    model.learn(10, reset_num_timesteps=False)
    assert model._gates_in_use and trained_at == list(range(55, 61))


def test_gates_train_every_gate_train_freq_updates():
    model = HRL2E(PointEnv(max_episode_steps=1000), n_low_level_policies=2, c=2, learning_starts=0,
                  gate_learning_starts=0, gate_train_freq=3, batch_size=4, gate_batch_size=4, **SMALL)
    calls = []
    model._train_gates = lambda: calls.append(model._n_updates) or 0.0
    model.learn(12)
    assert calls and all(n % 3 == 0 for n in calls)
    assert len(calls) == model._n_updates // 3


def test_low_level_done_uses_the_goal_before_the_step():
    """done_judge_low(goal) of the authors' code: ||g_t|| <= threshold, g_t the goal the action was taken for."""
    model = HRL2E(PointEnv(max_episode_steps=1000), n_low_level_policies=2, c=4, learning_starts=10**6,
                  low_level_done_threshold=1.5, **SMALL)
    model.learn(200)
    buf = model.replay_buffer
    goals = buf.observations[:200, 0, 3:]
    np.testing.assert_array_equal(buf.dones[:200, 0], (np.linalg.norm(goals, axis=1) <= 1.5).astype(np.float32))
    assert 0 < buf.dones[:200, 0].sum() < 200


class SuccessEverySixSteps(PointEnv):
    """PointEnv whose episodes never end on success (the authors' training episodes) and whose
    ``is_success`` holds at every sixth step."""

    def step(self, action):
        obs, reward, _, truncated, info = super().step(action)
        return obs, reward, False, truncated, {"is_success": self.t % 6 == 0}


@pytest.mark.parametrize("done_on_success", [False, True])
def test_high_level_done_on_success(done_on_success):
    env = SuccessEverySixSteps(max_episode_steps=1000)
    model = HRL2E(env, n_low_level_policies=2, c=3, learning_starts=10**6, high_level_done_on_success=done_on_success, **SMALL)
    model.learn(30)
    high = model.high_level_replay_buffer
    assert high.size() == 10  # segments end at t = 3, 6, ..., 30; success at t = 6, 12, ..., 30
    expected = np.array([i % 2 == 1 for i in range(10)], dtype=np.float32) if done_on_success else np.zeros(10)
    np.testing.assert_array_equal(high.dones[:10], expected)
