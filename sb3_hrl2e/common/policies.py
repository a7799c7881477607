"""What HRL2E's and HAC's policies share beside their networks: the fused optimizer by default and a
training-mode switch that SB3 can call on every step at no cost."""

from __future__ import annotations

from typing import Any, Optional

import torch as th
from stable_baselines3.common.policies import BasePolicy
from torch import nn


def default_optimizer_kwargs(optimizer_class: type[th.optim.Optimizer], optimizer_kwargs: Optional[dict[str, Any]]) -> Optional[dict[str, Any]]:
    """``optimizer_kwargs`` as given, or for Adam with none given ``{"fused": True}``: one fused kernel
    per step, about 10x faster than PyTorch's default per-tensor loop on CPU, the same update
    (HAC's AntMaze preset: 1.17x the env steps/s of training, docs/benchmarks.md)."""
    if optimizer_kwargs is None and optimizer_class is th.optim.Adam:
        return {"fused": True}
    return optimizer_kwargs


class HierarchicalPolicy(BasePolicy):
    """An SB3 ``BasePolicy`` whose networks with an optimizer are listed by ``trained_networks``;
    target networks stay in eval mode."""

    @property
    def trained_networks(self) -> list[nn.Module]:
        """The networks with an optimizer, in a fixed order."""
        raise NotImplementedError

    def set_training_mode(self, mode: bool) -> None:
        """Switch the trained networks to train/eval mode; target networks always stay in eval mode.
        SB3 calls this on every step (acting, then training); when nothing changes it returns at once."""
        nets = self.trained_networks
        if self.training == mode and all(net.training == mode for net in nets):
            return
        for net in nets:
            net.train(mode)
        self.training = mode
