"""Run this checkout's code in a fresh interpreter, as a user's shell would."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run_python(args, cwd, timeout=300, **env):
    """``python *args`` in ``cwd`` with this checkout first on the path, ``MUJOCO_GL=egl`` and ``env``
    on top of ours; returns the ``CompletedProcess`` with text stdout and stderr."""
    path = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "MUJOCO_GL": "egl", "PYTHONPATH": path, **env}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
