"""Real learning runs, small enough for CI (about a minute each on one core)."""

import pytest

from sb3_hrl2e import HIRO, HRL2E
from sb3_hrl2e.common.evaluation import evaluate_success
from tests.toy_env import PointEnv

# A point that must travel 5 units (10+ steps) from a random start to (4, 3); c = 5, so the high level
# has to chain at least two subgoals. Noise is larger than the ant defaults: here the action range is
# +-1 and the goal range +-2.
TASK = dict(target=(4.0, 3.0), max_episode_steps=40, start_noise=1.0)
HYPER = dict(
    c=5, learning_starts=500, gate_learning_starts=1000, learning_rate=1e-3, actor_learning_rate=1e-3,
    high_level_exploration_noise=0.2, low_level_exploration_noise=0.2,
    high_level_target_policy_noise=0.2, high_level_target_noise_clip=0.5,
    low_level_target_policy_noise=0.2, low_level_target_noise_clip=0.5,
    policy_kwargs=dict(net_arch=[64, 64]), seed=0,
)


def success_rate(model, n_episodes=20):
    return evaluate_success(model, PointEnv(**TASK), n_episodes, seed=1000).success_rate


def best_success_rate(algo, budget):
    """Train for ``budget`` steps, evaluating every 1000 steps from 5000 on; the best rate reached."""
    model = algo(PointEnv(**TASK), **HYPER)
    model.learn(5000)
    rates = [success_rate(model)]
    while model.num_timesteps < budget:
        model.learn(1000, reset_num_timesteps=False)
        rates.append(success_rate(model))
    return max(rates), rates


@pytest.mark.slow
def test_hrl2e_learns_to_reach_the_target():
    best, rates = best_success_rate(HRL2E, 7000)
    assert best >= 0.8, rates  # seed 0, measured here: 1.0 within 7000 steps


@pytest.mark.slow
def test_hiro_learns_on_the_same_task():
    best, rates = best_success_rate(HIRO, 7000)
    assert best >= 0.5, rates
