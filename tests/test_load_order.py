"""Rendering with EGL and training in one process, in either order (the default torch wheel ships
triton, whose LLVM clashed with Mesa's; see ``sb3_hrl2e.common.triton_first``)."""

import sys

import pytest

from sb3_hrl2e.common import triton_first
from tests.processes import run_python

RENDER = """
import gymnasium, envs
env = gymnasium.make("hrl2e/AntMaze-v0", render_mode="rgb_array", width=32, height=32)
env.reset(seed=0)
assert env.render().std() > 0
env.close()
"""
TRAIN_SAVE_LOAD_PREDICT = """
from sb3_hrl2e import HRL2E
from sb3_hrl2e.common.evaluation import evaluate_success
from sb3_hrl2e.common.wrappers import make_goal_conditioned_env
model = HRL2E("AntMaze", learning_starts=20, batch_size=8, gate_learning_starts=30, gate_batch_size=8, buffer_size=100,
              policy_kwargs=dict(net_arch=[16, 16]), seed=0)
model.learn(50)
model.save("agent.zip")
obs = model.env.reset()
loaded = HRL2E.load("agent.zip")
action, _ = loaded.predict(obs, deterministic=True)
assert action.shape == (1, 8)
evaluate_success(loaded, make_goal_conditioned_env("AntMaze", max_episode_steps=10), n_episodes=1)
"""


def test_render_then_train_save_load_predict_evaluate_then_render_again(tmp_path, needs_gl):
    result = run_python(["-c", RENDER + TRAIN_SAVE_LOAD_PREDICT + RENDER], tmp_path)
    assert result.returncode == 0, f"rc {result.returncode} (-11: segfault)\n{result.stderr[-3000:]}"


def test_without_triton_nothing_is_loaded(monkeypatch):
    monkeypatch.delitem(sys.modules, "triton", raising=False)
    monkeypatch.setattr(triton_first.importlib.util, "find_spec", lambda name: None)
    monkeypatch.setattr(triton_first.ctypes, "CDLL", lambda *args, **kwargs: pytest.fail("loaded a library"))
    triton_first.preload_triton()
