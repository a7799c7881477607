"""``device=`` puts every network and buffer sample on the requested device; CUDA runs the same code
path (skipped where CUDA is absent) and saves/loads to identical deterministic actions."""

import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HRL2E
from tests.toy_env import PointEnv, deterministic_actions

SMALL = dict(policy_kwargs=dict(net_arch=[16, 16]), learning_starts=50, gate_learning_starts=80, batch_size=16,
             gate_batch_size=16, c=4, seed=0)

DEVICES = [
    "cpu",
    pytest.param("cuda", marks=pytest.mark.skipif(not th.cuda.is_available(), reason="CUDA is not available")),
]


@pytest.mark.parametrize("device", DEVICES)
def test_learn_save_load_on_device(device, tmp_path):
    model = HRL2E(PointEnv(), device=device, **SMALL)
    model.learn(300)
    assert model._n_updates == 250 and model._n_high_level_updates > 0  # every update ran on the device
    expected = th.device(device).type
    for name, tensor in [*model.policy.named_parameters(), *model.policy.named_buffers()]:
        assert tensor.device.type == expected, name
    for buffer in (model.replay_buffer, model.high_level_replay_buffer, model.gate_replay_buffer):
        assert th.device(buffer.device).type == expected

    model.save(tmp_path / "agent")
    loaded = HRL2E.load(tmp_path / "agent.zip", env=PointEnv(), device=device)
    assert all(p.device.type == expected for p in loaded.policy.parameters())
    np.testing.assert_allclose(deterministic_actions(model), deterministic_actions(loaded), rtol=0, atol=1e-6)
    loaded.learn(50, reset_num_timesteps=False)
    assert loaded.num_timesteps == 350
