"""sb3-hrl2e: HRL2E, HIRO and HAC for Stable-Baselines3."""

from sb3_hrl2e.hac import HAC
from sb3_hrl2e.hiro import HIRO
from sb3_hrl2e.hrl2e import HRL2E, Gates, HighLevelTD3, HRL2EPolicy, LowLevelEnsemble

__version__ = "0.1.0"

__all__ = ["HRL2E", "HIRO", "HAC", "HRL2EPolicy", "HighLevelTD3", "LowLevelEnsemble", "Gates", "__version__"]
