"""HIRO (Nachum et al. 2018, https://arxiv.org/abs/1805.08296) as HRL2E's K = 1 case."""

from __future__ import annotations

from typing import Any

from sb3_hrl2e.hrl2e.hrl2e import HRL2E


class HIRO(HRL2E):
    """HIRO: HRL2E with one low-level policy and no Gates, so the paper's comparison runs through
    the same code (as SB3's DDPG is TD3 with other defaults). With K = 1, Eq. 12 reduces to TD3's
    clipped double-Q target (Eq. 1) and the off-policy correction uses the single low-level actor.

    Takes every argument of ``HRL2E``; only the default of ``n_low_level_policies`` differs.
    """

    def __init__(self, env: Any, policy: Any = "MlpPolicy", n_low_level_policies: int = 1, **kwargs: Any):
        super().__init__(env, policy, n_low_level_policies=n_low_level_policies, **kwargs)
