"""Ensemble layers with stacked weights: K networks evaluated by one batched matmul per layer.

``VectorizedLinear`` holds ``weight`` of shape ``(K, in, out)`` and ``bias`` of shape ``(K, 1, out)``.
It accepts either a per-member input ``(K, B, in)`` (member k sees its own batch) or a shared input
``(B, in)`` (every member sees the same batch: broadcast to ``(K, B, in)`` with a zero stride, no
copy). Either way a layer is one ``baddbmm`` with the bias fused and a contiguous ``(K, B, out)``
result, so the next layer reads it without a copy. Each member is initialised like a fresh
``nn.Linear`` (uniform in ``+-1/sqrt(in)`` for weight and bias), so an ensemble of K layers is
distributed exactly like K separate ``nn.Linear`` layers.
"""

from __future__ import annotations

import copy
import math
from contextlib import contextmanager
from typing import Iterator, Optional

import torch as th
from torch import nn


class VectorizedLinear(nn.Module):
    """K independent affine maps ``y_k = x_k W_k + b_k`` computed together.

    :param in_features: input size of every member
    :param out_features: output size of every member
    :param n_members: number of stacked members K
    """

    def __init__(self, in_features: int, out_features: int, n_members: int):
        super().__init__()
        if n_members < 1:
            raise ValueError(f"n_members must be >= 1, got {n_members}")
        self.in_features = in_features
        self.out_features = out_features
        self.n_members = n_members
        self.weight = nn.Parameter(th.empty(n_members, in_features, out_features))
        self.bias = nn.Parameter(th.empty(n_members, 1, out_features))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        """Initialise each member like ``nn.Linear``: U(-1/sqrt(in), 1/sqrt(in)) for weight and bias."""
        bound = 1.0 / math.sqrt(self.in_features)
        nn.init.uniform_(self.weight, -bound, bound)
        nn.init.uniform_(self.bias, -bound, bound)

    def forward(self, x: th.Tensor, members: Optional[slice] = None) -> th.Tensor:
        """Apply the members to ``x``.

        :param x: ``(K', B, in)`` one batch per selected member, or ``(B, in)`` shared by all
        :param members: a slice selecting K' of the K members (default: all)
        :return: ``(K', B, out)``
        """
        weight = self.weight if members is None else self.weight[members]
        bias = self.bias if members is None else self.bias[members]
        n, shape = weight.shape[0], tuple(x.shape)
        if x.dim() == 2:
            x = x.expand(n, -1, -1)  # a shared batch feeds every member, without a copy
        if x.dim() != 3 or x.shape[0] != n or x.shape[2] != self.in_features:
            raise ValueError(
                f"VectorizedLinear expects input (B, {self.in_features}) or ({n}, B, {self.in_features}), "
                f"got {shape}"
            )
        return th.baddbmm(bias, x, weight)

    def extra_repr(self) -> str:
        return f"in_features={self.in_features}, out_features={self.out_features}, n_members={self.n_members}"


class VectorizedMLP(nn.Module):
    """K stacked MLPs ``in -> net_arch... -> out`` with ReLU between layers.

    The ReLU runs in place on each layer's fresh ``baddbmm`` output (whose backward does not need
    it): on CPU that is about 3x faster than PyTorch's out-of-place ``relu``, same values.

    :param in_dim: input size
    :param out_dim: output size
    :param n_members: number of stacked networks K
    :param net_arch: hidden layer sizes (the paper and the authors' code use ``[300, 300]``)
    :param squash_output: end with ``tanh`` (actors)
    """

    def __init__(
        self,
        in_dim: int,
        out_dim: int,
        n_members: int,
        net_arch: tuple[int, ...] | list[int] = (300, 300),
        squash_output: bool = False,
    ):
        super().__init__()
        sizes = [in_dim, *net_arch, out_dim]
        self.layers = nn.ModuleList(VectorizedLinear(a, b, n_members) for a, b in zip(sizes[:-1], sizes[1:]))
        self.squash_output = squash_output
        self.n_members = n_members

    def forward(self, x: th.Tensor, members: Optional[slice] = None) -> th.Tensor:
        """:param x: ``(K', B, in)`` or shared ``(B, in)``; :return: ``(K', B, out)``."""
        for layer in self.layers[:-1]:
            x = th.relu_(layer(x, members))
        x = self.layers[-1](x, members)
        return th.tanh(x) if self.squash_output else x


def frozen_copy(module: nn.Module) -> nn.Module:
    """A target network: a deep copy without gradients, in eval mode."""
    target = copy.deepcopy(module)
    target.requires_grad_(False)
    return target.train(False)


@contextmanager
def without_parameter_grads(module: nn.Module) -> Iterator[nn.Module]:
    """Evaluate ``module`` with its parameters frozen (gradients still flow to its inputs): an actor
    loss backpropagates through the critic to the action without computing the critic's weight
    gradients, which its optimizer would discard anyway."""
    flags = [p.requires_grad for p in module.parameters()]
    module.requires_grad_(False)
    try:
        yield module
    finally:
        for p, flag in zip(module.parameters(), flags):
            p.requires_grad_(flag)
