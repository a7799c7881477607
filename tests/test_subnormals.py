"""Subnormal floats are kept out of training: they stick in Adam's moments and slow every CPU op."""

import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HRL2E
from sb3_hrl2e.common.numerics import subnormals_are_flushed, subnormals_flushed, zero_subnormal_state
from tests.toy_env import PointEnv

TINY = th.finfo(th.float32).tiny  # smallest normal float32, 1.2e-38
SMALLEST = 2.0**-149  # smallest subnormal float32, 1.4e-45


def test_a_decaying_first_moment_sticks_at_the_smallest_subnormal():
    """Why zeroing is needed: beta1 * (smallest subnormal) rounds back to itself, forever."""
    moment = th.tensor([SMALLEST], dtype=th.float32)
    assert moment.item() > 0
    assert (moment * 0.9).item() == moment.item()


def test_zero_subnormal_state_zeroes_only_subnormal_entries():
    weight = th.nn.Parameter(th.ones(4))
    optimizer = th.optim.Adam([weight], lr=1e-3)
    weight.grad = th.ones(4)
    optimizer.step()
    state = optimizer.state[weight]
    state["exp_avg"].copy_(th.tensor([SMALLEST, TINY / 2, TINY, -1e-3]))
    state["exp_avg_sq"].copy_(th.tensor([2.0, -TINY / 8, 0.0, 5e-30]))
    zero_subnormal_state(optimizer)
    np.testing.assert_array_equal(state["exp_avg"].numpy(), np.array([0.0, 0.0, TINY, -1e-3], dtype=np.float32))
    np.testing.assert_array_equal(state["exp_avg_sq"].numpy(), np.array([2.0, 0.0, 0.0, 5e-30], dtype=np.float32))


@pytest.mark.skipif(not th.set_flush_denormal(False), reason="this CPU cannot flush subnormals")
def test_training_flushes_subnormals_and_restores_the_mode_after(monkeypatch):
    assert not subnormals_are_flushed()
    with subnormals_flushed():
        assert subnormals_are_flushed()
        assert (th.tensor([TINY]) / 4).item() == 0.0
    assert not subnormals_are_flushed()

    model = HRL2E(PointEnv(), policy_kwargs=dict(net_arch=[8]), learning_starts=20, batch_size=8, c=3, seed=0)
    seen = []
    train_low_level = model._train_low_level
    monkeypatch.setattr(model, "_train_low_level", lambda n: seen.append(subnormals_are_flushed()) or train_low_level(n))
    model.learn(30)
    assert seen and all(seen)
    assert not subnormals_are_flushed()
    th.set_flush_denormal(True)  # a user's own setting survives training
    try:
        model.learn(5, reset_num_timesteps=False)
        assert subnormals_are_flushed()
    finally:
        th.set_flush_denormal(False)


def test_training_zeroes_every_optimizers_subnormal_state_every_interval(monkeypatch):
    import sb3_hrl2e.common.base as base

    model = HRL2E(PointEnv(), policy_kwargs=dict(net_arch=[8]), learning_starts=20, batch_size=8, c=3, seed=0)
    model.learn(25)
    zeroed = []
    monkeypatch.setattr(base, "zero_subnormal_state", zeroed.append)
    model._n_updates = base.SUBNORMAL_ZEROING_INTERVAL - 2
    model.train(1, 8)
    assert zeroed == []
    model.train(1, 8)  # the interval's update
    assert zeroed == [net.optimizer for net in model.policy.trained_networks] and len(zeroed) == 5
