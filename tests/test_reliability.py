"""Nothing is lost on interruption, resumed training starts from the checkpoint, bad files are refused."""

import os
import stat
import subprocess
import sys
import textwrap

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HAC, HIRO, HRL2E
from sb3_hrl2e.common.numerics import NonFiniteError
from tests.test_save_load import SMALL
from tests.toy_env import PointEnv, deterministic_actions


def test_killed_save_leaves_previous_file_loadable(tmp_path):
    path = tmp_path / "agent.zip"
    model = HRL2E(PointEnv(), **SMALL)
    model.learn(100)
    model.save(path)
    expected = deterministic_actions(model, 50)
    before = path.read_bytes()
    # A second process starts saving over the same file and is SIGKILLed in the middle of it.
    script = textwrap.dedent(
        f"""
        import sys, time, torch
        sys.path.insert(0, {str(tmp_path.parent.parent)!r})
        from sb3_hrl2e import HRL2E
        from tests.toy_env import PointEnv
        model = HRL2E.load({str(path)!r}, env=PointEnv())
        def stalled_save(*args, **kwargs):
            print("SAVING", flush=True)
            time.sleep(120)
        torch.save = stalled_save
        model.save({str(path)!r})
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, cwd=str(_repo_root()))
    assert proc.stdout.readline().strip() == "SAVING"
    assert any(p.name.endswith(".tmp") for p in tmp_path.iterdir())  # the new archive is being written aside
    proc.kill()
    proc.wait()
    assert path.read_bytes() == before
    np.testing.assert_array_equal(deterministic_actions(HRL2E.load(path, env=PointEnv()), 50), expected)


def _repo_root():
    import pathlib

    return pathlib.Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640)])
def test_saved_files_get_the_mode_of_a_normal_write(umask, mode, tmp_path):
    model = HRL2E(PointEnv(), **SMALL)
    old_umask = os.umask(umask)
    try:
        model.save(tmp_path / "agent.zip")
        model.save_replay_buffer(tmp_path / "buffers.pkl")
        (tmp_path / "kept.zip").touch(mode=0o600)
        model.save(tmp_path / "kept.zip")
    finally:
        os.umask(old_umask)
    assert stat.S_IMODE((tmp_path / "agent.zip").stat().st_mode) == mode
    assert stat.S_IMODE((tmp_path / "buffers.pkl").stat().st_mode) == mode
    assert stat.S_IMODE((tmp_path / "kept.zip").stat().st_mode) == 0o600  # an existing file keeps its mode, as with open()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["agent.zip", "buffers.pkl", "kept.zip"]  # no temporary file left


def test_resume_restores_weights_optimizers_buffers_and_counters(tmp_path):
    model = HRL2E(PointEnv(), **SMALL)
    model.learn(300)
    model.save(tmp_path / "ckpt.zip")
    model.save_replay_buffer(tmp_path / "ckpt_buffers.pkl")
    resumed = HRL2E.load(tmp_path / "ckpt.zip", env=PointEnv())
    resumed.load_replay_buffer(tmp_path / "ckpt_buffers.pkl")
    assert resumed.num_timesteps == 300 and resumed._n_updates == model._n_updates
    for name, tensor in model.policy.state_dict().items():
        th.testing.assert_close(resumed.policy.state_dict()[name], tensor, msg=name)
    for net in ("low_level.critic", "low_level.actor", "high_level.critic", "high_level.actor", "gates"):
        saved = model.policy.get_submodule(net).optimizer.state_dict()["state"]
        loaded = resumed.policy.get_submodule(net).optimizer.state_dict()["state"]
        for key in saved:
            th.testing.assert_close(loaded[key]["exp_avg_sq"], saved[key]["exp_avg_sq"], msg=net)
            assert loaded[key]["step"] == saved[key]["step"]
    np.testing.assert_array_equal(resumed.replay_buffer.actions, model.replay_buffer.actions)
    np.testing.assert_array_equal(resumed.high_level_replay_buffer.rewards, model.high_level_replay_buffer.rewards)
    np.testing.assert_array_equal(resumed.gate_replay_buffer.inputs, model.gate_replay_buffer.inputs)
    resumed.learn(100, reset_num_timesteps=False)
    assert resumed.num_timesteps == 400 and resumed.replay_buffer.size() == 400


class NaNReward(gym.Wrapper):
    """Returns a NaN reward from step ``at`` on."""

    def __init__(self, env, at):
        super().__init__(env)
        self.at, self.t = at, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.t += 1
        return obs, float("nan") if self.t >= self.at else reward, terminated, truncated, info


def test_nan_reward_stops_training_with_the_step(tmp_path):
    model = HRL2E(NaNReward(PointEnv(max_episode_steps=1000), at=120), **SMALL)
    model.save(tmp_path / "last_good.zip")
    with pytest.raises(NonFiniteError, match=r"non-finite reward \[nan\] .* at step 120"):
        model.learn(500)
    HRL2E.load(tmp_path / "last_good.zip")


def test_diverging_loss_names_the_network(tmp_path):
    model = HRL2E(PointEnv(), **SMALL)
    model.learn(100)
    with th.no_grad():
        model.policy.high_level.critic.layers[-1].bias.fill_(float("inf"))
    with pytest.raises(NonFiniteError, match=r"high-level critic loss is not finite .* at step 100"):
        for _ in range(model.c):
            model.train(1, SMALL["batch_size"])


def test_truncated_or_foreign_files_are_refused(tmp_path):
    model = HIRO(PointEnv(), **SMALL)
    model.save(tmp_path / "hiro.zip")
    data = (tmp_path / "hiro.zip").read_bytes()
    (tmp_path / "truncated.zip").write_bytes(data[: len(data) // 2])
    (tmp_path / "notes.zip").write_text("not an archive")
    with pytest.raises(ValueError, match="not a complete agent archive"):
        HIRO.load(tmp_path / "truncated.zip")
    with pytest.raises(ValueError, match="not a complete agent archive"):
        HIRO.load(tmp_path / "notes.zip")
    with pytest.raises(ValueError, match=r"holds a HIRO agent, not HRL2E: load it with HIRO.load\(\)"):
        HRL2E.load(tmp_path / "hiro.zip")
    with pytest.raises(ValueError, match=r"holds a HIRO agent, not HAC: load it with HIRO.load\(\)"):
        HAC.load(tmp_path / "hiro.zip")
    with pytest.raises(FileNotFoundError, match="no agent file"):
        HRL2E.load(tmp_path / "missing")
    assert HIRO.load(tmp_path / "hiro").n_low_level_policies == 1  # the suffix may be omitted, as in SB3
