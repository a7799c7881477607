"""sb3-hrl2e: HRL2E, HIRO and HAC for Stable-Baselines3."""

from sb3_hrl2e.common.notices import drop_adroit_notice
from sb3_hrl2e.common.triton_first import preload_triton

preload_triton()  # before torch or a GL context can load triton's LLVM in the wrong order (see the module)
drop_adroit_notice()  # before envs.resolve_env_id imports gymnasium-robotics

from sb3_hrl2e.hac import HAC  # noqa: E402
from sb3_hrl2e.hiro import HIRO  # noqa: E402
from sb3_hrl2e.hrl2e import HRL2E, Gates, HighLevelTD3, HRL2EPolicy, LowLevelEnsemble  # noqa: E402

__version__ = "0.1.0"

__all__ = ["HRL2E", "HIRO", "HAC", "HRL2EPolicy", "HighLevelTD3", "LowLevelEnsemble", "Gates", "__version__"]
