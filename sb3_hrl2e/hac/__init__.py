"""HAC (Levy et al., ICLR 2019) with two levels and TD3 per level, the HRL2E paper's baseline."""

from sb3_hrl2e.hac.hac import HAC
from sb3_hrl2e.hac.policies import HACPolicy, HACState

__all__ = ["HAC", "HACPolicy", "HACState"]
