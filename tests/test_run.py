"""A few hundred steps of HRL2E and HIRO on the ant tasks: every part of the update runs and logs."""

import pytest

from sb3_hrl2e import HIRO, HRL2E


@pytest.mark.parametrize("env", ["AntMaze", "AntPush", "AntFall"])
@pytest.mark.parametrize("algo", [HRL2E, HIRO])
def test_learn_on_ant_tasks(algo, env):
    model = algo(env, learning_starts=100, gate_learning_starts=150, batch_size=16, gate_batch_size=16,
                 policy_kwargs=dict(net_arch=[32, 32]), seed=0)
    model.learn(300)
    logged = model.logger.name_to_value
    assert model._n_updates == 200
    assert model.high_level_replay_buffer.size() == 30 and model.replay_buffer.size() == 300
    for key in ("train/low/critic_loss", "train/low/actor_loss", "train/high/critic_loss", "train/high/correction_changed"):
        assert key in logged, key
    if algo is HRL2E:
        assert "train/gates/loss" in logged and model.gate_replay_buffer.sizes.sum() == 20  # segments after the warm-up
        assert sum(logged[f"train/low/member_{k}_chosen"] for k in range(3)) == pytest.approx(1.0)
