"""``init_seed`` seeds the networks' initial weights alone; ``seed`` seeds everything else (env,
warm-up actions and goals, exploration, sampling, gate draws). Unset, it is ``seed``."""

import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HAC, HIRO, HRL2E
from sb3_hrl2e.zoo.register import check_hyperparams
from tests.toy_env import PointEnv

SMALL = dict(policy_kwargs=dict(net_arch=[16, 16]), learning_starts=40, gate_learning_starts=30, batch_size=16, buffer_size=1000, c=5)
HAC_SMALL = dict(c=4, goal_threshold=0.5, learning_starts=40, batch_size=16, policy_kwargs=dict(net_arch=[16, 16]))


def weights(model) -> th.Tensor:
    return th.cat([p.detach().flatten() for p in model.policy.state_dict().values() if p.is_floating_point()])


def stored_actions(model) -> np.ndarray:
    return model.replay_buffer.actions[: model.replay_buffer.size()].copy()


def trained(steps: int, algo=HRL2E, **kwargs):
    """A model and its starting weights, after ``steps`` of learning (each run built and trained
    before the next is built: SB3 seeds the global generators when a model is built)."""
    model = algo(PointEnv(), **kwargs)
    start = weights(model)
    return model.learn(steps), start


def test_unset_init_seed_is_the_seed_for_the_start_and_the_whole_run():
    (a, start_a), (b, start_b) = trained(150, seed=3, **SMALL), trained(150, seed=3, init_seed=3, **SMALL)
    runs = [a, b]
    assert th.equal(start_a, start_b) and th.equal(weights(a), weights(b))
    np.testing.assert_array_equal(stored_actions(runs[0]), stored_actions(runs[1]))
    np.testing.assert_array_equal(runs[0].gate_replay_buffer.scores, runs[1].gate_replay_buffer.scores)


@pytest.mark.parametrize("algo", [HRL2E, HIRO])
def test_init_seed_gives_the_start_of_the_run_with_that_seed(algo):
    """What the crossing experiment relies on: seed 0 with init_seed 1 starts from seed 1's networks."""
    assert th.equal(weights(algo(PointEnv(), seed=0, init_seed=1, **SMALL)), weights(algo(PointEnv(), seed=1, **SMALL)))
    assert not th.equal(weights(algo(PointEnv(), seed=0, **SMALL)), weights(algo(PointEnv(), seed=1, **SMALL)))


def test_same_init_seed_with_different_seeds_starts_alike_then_diverges():
    (a, start_a), (b, start_b) = (trained(150, seed=s, init_seed=7, **SMALL) for s in (0, 1))
    runs = [a, b]
    assert th.equal(start_a, start_b)
    assert not np.array_equal(stored_actions(runs[0]), stored_actions(runs[1]))  # warm-up and exploration differ
    assert (weights(runs[0]) - weights(runs[1])).abs().max() > 1e-3


def test_init_seed_leaves_the_runs_other_draws_alone():
    """Same seed, different starts: the warm-up (random actions, random goals, env resets) is the
    same step for step, because the networks are built from a generator of their own."""
    warmup_only = {**SMALL, "learning_starts": 120}
    (a, start_a), (b, start_b) = (trained(100, seed=5, init_seed=i, **warmup_only) for i in (0, 1))
    runs = [a, b]
    assert not th.equal(start_a, start_b)
    np.testing.assert_array_equal(stored_actions(runs[0]), stored_actions(runs[1]))
    np.testing.assert_array_equal(runs[0].replay_buffer.observations[:100], runs[1].replay_buffer.observations[:100])


def test_torch_stream_after_building_does_not_depend_on_init_seed():
    """Exploration noise, gate draws, correction candidates and target smoothing come from torch's
    generator after the build: its state must be the one ``seed`` gave, whatever ``init_seed`` is."""
    draws = []
    for init_seed in (1, 2):
        HRL2E(PointEnv(), seed=5, init_seed=init_seed, **SMALL)
        draws.append(th.rand(4))
    assert th.equal(draws[0], draws[1])


def test_hac_takes_init_seed_too():
    assert th.equal(weights(HAC(PointEnv(), seed=0, init_seed=1, **HAC_SMALL)), weights(HAC(PointEnv(), seed=1, **HAC_SMALL)))


def test_init_seed_is_saved_and_loaded(tmp_path):
    model = HRL2E(PointEnv(), seed=0, init_seed=4, **SMALL)
    model.save(tmp_path / "agent.zip")
    loaded = HRL2E.load(tmp_path / "agent.zip", env=PointEnv())
    assert loaded.init_seed == 4 and th.equal(weights(loaded), weights(model))


@pytest.mark.parametrize("bad", [-1, 1.5, "1"])
def test_bad_init_seed_names_what_is_accepted(bad):
    with pytest.raises(ValueError, match=r"init_seed must be an integer >= 0, got"):
        HRL2E(PointEnv(), seed=0, init_seed=bad, **SMALL)


def test_init_seed_is_a_zoo_hyperparameter():
    """So ``sb3-hrl2e train ... -params init_seed:1`` reaches the constructor."""
    check_hyperparams("hrl2e", {"init_seed": 1})
    check_hyperparams("hac", {"init_seed": 1})
