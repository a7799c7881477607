"""Everything round-trips through one .zip and the replay-buffer file; learning continues after load."""

import numpy as np
import pytest

from sb3_hrl2e import HIRO, HRL2E
from tests.toy_env import PointEnv, assert_same_networks_and_optimizers, deterministic_actions

SMALL = dict(policy_kwargs=dict(net_arch=[16, 16]), learning_starts=50, gate_learning_starts=80, batch_size=16,
             gate_batch_size=16, c=4, seed=0)


@pytest.mark.parametrize("algo", [HRL2E, HIRO])
def test_save_load_same_actions_and_every_network(algo, tmp_path):
    model = algo(PointEnv(), **SMALL)
    model.learn(300)
    model.save(tmp_path / "agent")
    loaded = algo.load(tmp_path / "agent.zip", env=PointEnv())
    np.testing.assert_array_equal(deterministic_actions(model), deterministic_actions(loaded))
    assert_same_networks_and_optimizers(model, loaded)
    assert loaded.num_timesteps == 300 and loaded.n_low_level_policies == model.n_low_level_policies
    loaded.learn(100, reset_num_timesteps=False)
    assert loaded.num_timesteps == 400 and loaded.replay_buffer.size() == 100  # buffers are not in the zip


def test_replay_buffers_round_trip(tmp_path):
    model = HRL2E(PointEnv(), **SMALL)
    model.learn(200)
    model.save_replay_buffer(tmp_path / "buffers")
    other = HRL2E(PointEnv(), **SMALL)
    other.load_replay_buffer(tmp_path / "buffers.pkl")
    np.testing.assert_array_equal(other.replay_buffer.observations, model.replay_buffer.observations)
    np.testing.assert_array_equal(other.high_level_replay_buffer.states, model.high_level_replay_buffer.states)
    np.testing.assert_array_equal(other.gate_replay_buffer.scores, model.gate_replay_buffer.scores)
    assert other.high_level_replay_buffer.size() == model.high_level_replay_buffer.size() >= 50
    assert other.gate_replay_buffer.sizes.sum() == model.gate_replay_buffer.sizes.sum() > 0
    other.learn(50)


def test_replay_buffer_of_another_ensemble_size_is_rejected(tmp_path):
    model = HRL2E(PointEnv(), **SMALL)
    model.learn(60)
    model.save_replay_buffer(tmp_path / "buffers.pkl")
    with pytest.raises(ValueError, match="saved with n_low_level_policies=3, but this model has n_low_level_policies=1"):
        HIRO(PointEnv(), **SMALL).load_replay_buffer(tmp_path / "buffers.pkl")


def test_replay_buffer_of_another_gate_input_is_rejected(tmp_path):
    model = HRL2E(PointEnv(), **SMALL)
    model.save_replay_buffer(tmp_path / "buffers.pkl")
    with pytest.raises(ValueError, match="saved with gate_input='state', but this model has gate_input='position'"):
        HRL2E(PointEnv(), gate_input="position", **SMALL).load_replay_buffer(tmp_path / "buffers.pkl")


@pytest.mark.parametrize("name,cls", [("hrl2e", HRL2E), ("hiro", HIRO)])
def test_zips_of_version_0_1_0_load_act_the_same_and_keep_learning(name, cls):
    """tests/fixtures/v0.1.0: agents saved by the first released code (commit 40a7b34), with the
    deterministic actions they took then (equal to float32 rounding: the layers' GEMMs are arranged
    differently since); settings added since take their defaults."""
    from pathlib import Path

    fixtures = Path(__file__).parent / "fixtures" / "v0.1.0"
    model = cls.load(fixtures / f"{name}_point.zip", env=PointEnv())
    np.testing.assert_allclose(deterministic_actions(model, n_steps=60), np.load(fixtures / f"{name}_point_actions.npy"),
                               rtol=0, atol=1e-6)
    assert model.gate_train_freq == 1 and model.warmup_goal_distribution == "uniform"
    model.learn(30, reset_num_timesteps=False)
    assert model.num_timesteps == 150
