"""The HRL2E authors' order of the low-level ensemble update, computed exactly with stacked members.

Their ``Ensemble_utils.en_update`` (github qin-you/HRL2E at 8bc8424, ``ensemble.py`` ~lines 88-131)
updates the members one after another: member k samples its batch, computes its Eq. 12 target
from all K target critics (~lines 99-106), takes its critic and actor steps and soft-updates its
targets (~lines 115-127), and only then does member k+1 compute its target. So member k's target
already sees the soft-updated target critics of members 0..k-1. The paper's Eq. 12 (and our
default, ``ensemble_update="simultaneous"``) computes every member's target from the same targets.

Here the members stay stacked under one optimizer: each member's target is computed in turn on a
copy of the target critics that receives, member by member, the soft update (Eq. 4) of the
critic that one Adam step on that member's Eq. 2 loss gives (:func:`adam_preview`). The real
update then takes one stacked step with every member's target, which gives every member the
parameters its own step in their order gives (Adam acts element-wise and a member's loss touches
only its own parameters), up to rounding. It costs K - 1 extra critic passes and target passes.
"""

from __future__ import annotations

import copy

import torch as th
from torch import nn

from sb3_hrl2e.hrl2e.policies import LowLevelEnsemble


def check_plain_adam(optimizer: th.optim.Optimizer) -> None:
    """Raise ``ValueError`` unless ``optimizer`` is Adam without weight decay, amsgrad or maximize,
    the step :func:`adam_preview` computes."""
    group = optimizer.param_groups[0]
    if type(optimizer) is not th.optim.Adam or group["weight_decay"] or group["amsgrad"] or group["maximize"]:
        raise ValueError(
            "ensemble_update='sequential' needs the low-level critics' optimizer to be plain Adam "
            f"(no weight_decay, amsgrad or maximize), got {type(optimizer).__name__} with {dict(group, params='...')}"
        )


def adam_preview(params: list[th.Tensor], grads: tuple[th.Tensor, ...], optimizer: th.optim.Adam) -> list[th.Tensor]:
    """The parameters one step of ``optimizer`` (plain Adam, :func:`check_plain_adam`) would give
    for ``grads``, without taking the step or touching its state."""
    group = optimizer.param_groups[0]
    (beta1, beta2), lr, eps = group["betas"], group["lr"], group["eps"]
    out = []
    for p, g in zip(params, grads):
        state = optimizer.state.get(p) or {}
        step = float(state["step"]) + 1 if state else 1.0
        m = (state["exp_avg"] * beta1 if state else 0.0) + (1 - beta1) * g
        v = (state["exp_avg_sq"] * beta2 if state else 0.0) + (1 - beta2) * g * g
        out.append(p - lr / (1 - beta1**step) * m / (v.sqrt() / (1 - beta2**step) ** 0.5 + eps))
    return out


def sequential_targets(ensemble: LowLevelEnsemble, obs: th.Tensor, actions: th.Tensor, next_obs: th.Tensor, rewards: th.Tensor,
                       dones: th.Tensor, gamma: float, noise_std: float, noise_clip: float, tau: float) -> tuple[th.Tensor, th.Tensor]:
    """Every member's Eq. 12 target in the authors' order (module docstring): batches per member
    obs (K, B, S + G), actions (K, B, A), next_obs (K, B, S + G), rewards and dones (K, B) -> targets
    (K, B) and the mean spread of the target min-Q over members."""
    k = ensemble.n_members
    targets: nn.Module = copy.deepcopy(ensemble.critic_target)  # members < j soft-updated as theirs are
    params = list(ensemble.critic.parameters())
    ys, spreads = [], []
    for j in range(k):
        with th.no_grad():
            y, spread = ensemble.member_target(j, next_obs[j], rewards[j], dones[j], gamma, noise_std, noise_clip, targets)
        ys.append(y)
        spreads.append(spread)
        if j == k - 1:
            break
        padded = th.stack(ys + [y] * (k - len(ys)))  # rows other than j do not reach member j's parameters
        grads = th.autograd.grad(ensemble.critic_loss(obs, actions, padded), params)  # Eq. 2, member j's part used
        twins = [j, k + j]  # member j's Q1 and Q2 in the stacked critic
        with th.no_grad():
            for target, stepped in zip(targets.parameters(), adam_preview(params, grads, ensemble.critic.optimizer)):
                target[twins] = th.lerp(target[twins], stepped[twins], tau)  # Eq. 4 for member j
    return th.stack(ys), th.stack(spreads).mean()
