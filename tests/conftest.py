"""Test settings: one torch thread (small nets run ~20x faster on these CPUs), MKL's CPU-independent
kernels (``MKL_CBWR=COMPATIBLE``), EGL rendering, a GL-availability probe that runs in a subprocess,
only when a test asks for it, and no matplotlib figure left open from one test to the next (the
figures tests inspect stay theirs)."""

import functools
import os
import subprocess
import sys

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
# MKL picks its kernels by CPU (AVX-512 on Intel, a generic path on AMD), and their rounding tips
# the ant's 1500-step episodes apart: agents/hac.zip's recorded returns (made on AMD EPYC) replay
# exactly on an Intel Xeon only with these kernels, which MKL reads at its first call
os.environ.setdefault("MKL_CBWR", "COMPATIBLE")

import torch  # noqa: E402

torch.set_num_threads(1)

GL_PROBE = "import mujoco; mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco><worldbody/></mujoco>'), 16, 16).close()"


@functools.lru_cache(maxsize=None)
def gl_available() -> bool:
    """Whether MuJoCo can create a GL context here (``MUJOCO_GL=egl`` needs Debian's libegl1),
    tried in a subprocess so that collecting the tests creates no context in this process."""
    return subprocess.run([sys.executable, "-c", GL_PROBE], capture_output=True, timeout=120).returncode == 0


@pytest.fixture
def needs_gl() -> None:
    """Skip the test when MuJoCo cannot render here."""
    if not gl_available():
        pytest.skip("no OpenGL backend for MuJoCo (MUJOCO_GL=egl needs libegl1)")


@pytest.fixture(autouse=True)
def _close_figures():
    """Close the figures a test drew (plot functions return theirs open, for the caller to look at)."""
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
