"""Rendering with EGL and training in one process, in either order (the default torch wheel ships
triton, whose LLVM clashed with Mesa's; see ``sb3_hrl2e.common.triton_first``)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from sb3_hrl2e.common import triton_first

ROOT = Path(__file__).resolve().parent.parent

RENDER = """
import gymnasium, envs
env = gymnasium.make("hrl2e/AntMaze-v0", render_mode="rgb_array", width=32, height=32)
env.reset(seed=0)
assert env.render().std() > 0
env.close()
"""
TRAIN_SAVE_LOAD_PREDICT = """
from sb3_hrl2e import HRL2E
model = HRL2E("AntMaze", learning_starts=20, batch_size=8, gate_learning_starts=30, gate_batch_size=8, buffer_size=100,
              policy_kwargs=dict(net_arch=[16, 16]), seed=0)
model.learn(50)
model.save("agent.zip")
obs = model.env.reset()
action, _ = HRL2E.load("agent.zip").predict(obs, deterministic=True)
assert action.shape == (1, 8)
"""


def _run(code: str, cwd: Path) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter with EGL rendering and this checkout first on the path."""
    env = {**os.environ, "MUJOCO_GL": "egl", "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def test_render_then_train_save_load_predict_then_render_again(tmp_path, needs_gl):
    result = _run(RENDER + TRAIN_SAVE_LOAD_PREDICT + RENDER, tmp_path)
    assert result.returncode == 0, f"rc {result.returncode} (-11: segfault)\n{result.stderr[-3000:]}"


def test_without_triton_nothing_is_loaded(monkeypatch):
    monkeypatch.delitem(sys.modules, "triton", raising=False)
    monkeypatch.setattr(triton_first.importlib.util, "find_spec", lambda name: None)
    monkeypatch.setattr(triton_first.ctypes, "CDLL", lambda *args, **kwargs: pytest.fail("loaded a library"))
    triton_first.preload_triton()
