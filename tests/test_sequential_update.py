"""``ensemble_update="sequential"``: the authors' member-by-member low-level update (``ensemble.py``
``en_update`` at 8bc8424), computed with stacked members, checked against a plain per-member
reference with one Adam optimizer per member, as theirs has."""

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from sb3_hrl2e import HRL2E
from sb3_hrl2e.hrl2e.sequential import adam_preview
from tests.toy_env import PointEnv

K, B, TAU, GAMMA = 3, 16, 0.2, 0.9  # a large tau makes the order's effect large


def model_with(update: str) -> HRL2E:
    return HRL2E(PointEnv(), seed=0, n_low_level_policies=K, ensemble_update=update, policy_delay=1, tau=TAU, gamma=GAMMA,
                 batch_size=B, low_level_target_policy_noise=0.0, policy_kwargs=dict(net_arch=[16, 16]))


def batches(n_updates: int) -> list[ReplayBufferSamples]:
    gen = th.Generator().manual_seed(1)
    rand = lambda *shape: th.rand(*shape, generator=gen) * 2 - 1  # noqa: E731
    return [ReplayBufferSamples(rand(K * B, 5), rand(K * B, 2), rand(K * B, 5), (rand(K * B, 1) > 0.8).float(), rand(K * B, 1))
            for _ in range(n_updates)]


def train(model: HRL2E, data: list[ReplayBufferSamples]) -> None:
    for batch in data:
        model.replay_buffer.sample = lambda n, batch=batch: batch
        model._n_updates += 1
        model._train_low_level(B)


class Member:
    """One member as plain tensors with its own Adam optimizers: actor, twin critics, targets."""

    def __init__(self, ensemble, j: int):
        def take(net, index):
            return [[p.detach()[index].clone().requires_grad_() for p in (layer.weight, layer.bias)] for layer in net.layers]

        self.actor, self.q = take(ensemble.actor, j), [take(ensemble.critic, j), take(ensemble.critic, K + j)]
        self.actor_target = [[p.detach().clone() for p in layer] for layer in self.actor]
        self.q_target = [[[p.detach().clone() for p in layer] for layer in q] for q in self.q]
        self.actor_opt = th.optim.Adam([p for layer in self.actor for p in layer], lr=ensemble.actor.optimizer.param_groups[0]["lr"])
        self.critic_opt = th.optim.Adam([p for q in self.q for layer in q for p in layer], lr=ensemble.critic.optimizer.param_groups[0]["lr"])


def mlp(layers, x, squash=False):
    for i, (w, b) in enumerate(layers):
        x = x @ w + b
        x = x.relu() if i < len(layers) - 1 else x
    return x.tanh() if squash else x


def reference(ensemble, data: list[ReplayBufferSamples], sequential: bool) -> list[Member]:
    """Their loop: member j's target from every member's target critics as they stand, then its
    critic, actor and soft updates; ``sequential=False`` freezes the targets for the whole update."""
    members = [Member(ensemble, j) for j in range(K)]
    for batch in data:
        split = [x.view(K, B, -1) for x in batch[:5]]
        frozen = [[[[p.clone() for p in layer] for layer in q] for q in m.q_target] for m in members]
        for j, m in enumerate(members):
            obs, act, next_obs, done, rew = (x[j] for x in split)
            with th.no_grad():
                next_act = mlp(m.actor_target, next_obs, squash=True)
                targets = [mm.q_target for mm in members] if sequential else frozen
                q = th.stack([th.min(*[mlp(q, th.cat([next_obs, next_act], 1)) for q in t]) for t in targets]).mean(0)
                y = rew + (1 - done) * GAMMA * q
            loss = sum(((mlp(q, th.cat([obs, act], 1)) - y) ** 2).mean() for q in m.q)
            m.critic_opt.zero_grad()
            loss.backward()
            m.critic_opt.step()
            actor_loss = -mlp(m.q[0], th.cat([obs, mlp(m.actor, obs, squash=True)], 1)).mean()
            m.actor_opt.zero_grad()
            actor_loss.backward()
            m.actor_opt.step()
            with th.no_grad():
                for online, target in [(m.actor, m.actor_target), *zip(m.q, m.q_target)]:
                    for layer, t_layer in zip(online, target):
                        for p, t in zip(layer, t_layer):
                            t.lerp_(p, TAU)
    return members


def largest_difference(ensemble, members: list[Member], member: int) -> float:
    m = members[member]
    pairs = [(ensemble.actor, m.actor, member), (ensemble.critic, m.q[0], member), (ensemble.critic, m.q[1], K + member),
             (ensemble.critic_target, m.q_target[0], member), (ensemble.actor_target, m.actor_target, member)]
    return max((layer.weight[i] - w).abs().max().item() + (layer.bias[i] - b).abs().max().item()
               for net, ref, i in pairs for layer, (w, b) in zip(net.layers, ref))


@pytest.mark.parametrize("n_updates", [1, 5])
def test_sequential_update_equals_the_member_by_member_loop(n_updates):
    model, data = model_with("sequential"), batches(n_updates)
    members = reference(model.policy.low_level, data, sequential=True)
    train(model, data)
    for j in range(K):
        assert largest_difference(model.policy.low_level, members, j) < 1e-6


def test_simultaneous_update_equals_the_loop_with_frozen_targets_and_not_the_sequential_one():
    model, data = model_with("simultaneous"), batches(20)
    frozen, sequential = (reference(model.policy.low_level, data, s) for s in (False, True))
    train(model, data)
    assert max(largest_difference(model.policy.low_level, frozen, j) for j in range(K)) < 1e-6
    assert max(largest_difference(model.policy.low_level, sequential, j) for j in range(K)) > 1e-4


def test_adam_preview_is_the_step_adam_takes():
    p = th.randn(4, 3, requires_grad=True)
    opt = th.optim.Adam([p], lr=0.01)
    for _ in range(3):
        grad = th.randn(4, 3)
        preview = adam_preview([p], (grad,), opt)[0].detach().clone()
        p.grad = grad
        opt.step()
        np.testing.assert_allclose(preview.numpy(), p.detach().numpy(), atol=1e-7)


def test_sequential_update_asks_for_the_authors_reading_and_plain_adam():
    with pytest.raises(ValueError, match="ensemble_target='member_action'"):
        HRL2E(PointEnv(), ensemble_update="sequential", ensemble_target="own_action")
    with pytest.raises(ValueError, match=r"ensemble_update must be one of \('simultaneous', 'sequential'\)"):
        HRL2E(PointEnv(), ensemble_update="in turn")
    for kwargs in (dict(optimizer_class=th.optim.SGD), dict(optimizer_kwargs=dict(weight_decay=0.1))):
        with pytest.raises(ValueError, match="needs the low-level critics' optimizer to be plain Adam"):
            HRL2E(PointEnv(), ensemble_update="sequential", policy_kwargs=dict(net_arch=[8], **kwargs))
