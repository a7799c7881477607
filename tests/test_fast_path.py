"""The training step's fast path equals a plain eager reference: the same losses and the same updated
weights after two updates on a fixed mini-batch, for HRL2E (K = 3, Gates) and HIRO (K = 1).

The fast path stacks the members' weights (one ``baddbmm`` per layer), broadcasts shared inputs,
runs ReLU in place, feeds the twin critics one batch, scores the correction's candidates in chunks,
steps Adam fused and soft-updates in one ``lerp`` pass. The reference below does none of that: every
member is its own list of leaf tensors run with plain ops, Adam is PyTorch's per-tensor loop, the
correction scores one sample at a time, and Polyak is ``(1 - tau) * target + tau * online``. Both
run in float64, so any difference is a different computation, not rounding.
"""

import numpy as np
import pytest
import torch as th
from torch.nn import functional as F

import sb3_hrl2e.common.correction as correction
from sb3_hrl2e import HIRO, HRL2E
from tests.toy_env import PointEnv

TOLERANCE = dict(rtol=1e-9, atol=1e-11)
SETTINGS = dict(policy_kwargs=dict(net_arch=[16, 16]), c=4, batch_size=8, gate_batch_size=6, policy_delay=1,
                n_correction_candidates=2, low_level_target_policy_noise=0.0, high_level_target_policy_noise=0.0,
                learning_starts=10**6, seed=0, device="cpu")


# ----- the reference: one member at a time, plain ops -----


def member(mlp, k):
    """Member k of a stacked MLP as its own leaf tensors [(W, b), ...]."""
    return [(layer.weight[k].detach().clone().requires_grad_(), layer.bias[k, 0].detach().clone().requires_grad_())
            for layer in mlp.layers]


def run(params, x, squash=False):
    for i, (w, b) in enumerate(params):
        x = x @ w + b
        if i < len(params) - 1:
            x = F.relu(x)
    return th.tanh(x) if squash else x


def adam(members, lr):
    return th.optim.Adam([t for params in members for wb in params for t in wb], lr=lr, foreach=False, fused=False)


def step(optimizer, loss):
    optimizer.zero_grad()
    loss.backward()
    optimizer.step()
    return loss.item()


def polyak(online, target, tau):
    with th.no_grad():
        for params, target_params in zip(online, target):
            for (w, b), (tw, tb) in zip(params, target_params):
                tw.copy_((1 - tau) * tw + tau * w)  # Eq. 4
                tb.copy_((1 - tau) * tb + tau * b)


def stacked(members):
    """The reference's members stacked like a VectorizedMLP's layers: [(weight (K, in, out), bias (K, 1, out))]."""
    return [(th.stack([m[i][0] for m in members]), th.stack([m[i][1] for m in members])[:, None])
            for i in range(len(members[0]))]


def assert_same_weights(mlp, members):
    for layer, (weight, bias) in zip(mlp.layers, stacked(members)):
        th.testing.assert_close(layer.weight.detach(), weight.detach(), **TOLERANCE)
        th.testing.assert_close(layer.bias.detach(), bias.detach(), **TOLERANCE)


class LowLevelReference:
    """K TD3 members: Eq. 12 (``member_action``), Eq. 2, Eq. 3, Eq. 4, one member at a time."""

    def __init__(self, model):
        ens, k = model.policy.low_level, model.n_low_level_policies
        self.k, self.gamma, self.tau = k, model.gamma, model.tau
        self.actors = [member(ens.actor, j) for j in range(k)]
        self.actor_targets = [member(ens.actor_target, j) for j in range(k)]
        self.critics = [member(ens.critic, i) for i in range(2 * k)]  # Q1 of members 0..K-1, then Q2
        self.critic_targets = [member(ens.critic_target, i) for i in range(2 * k)]
        self.critic_optimizer = adam(self.critics, model.learning_rate)
        self.actor_optimizer = adam(self.actors, model.actor_learning_rate)

    def update(self, obs, actions, next_obs, rewards, dones):
        k = self.k
        with th.no_grad():
            targets = []
            for j in range(k):  # member j's batch
                next_action = run(self.actor_targets[j], next_obs[j], squash=True)
                x = th.cat([next_obs[j], next_action], dim=-1)
                mins = [th.minimum(run(self.critic_targets[m], x), run(self.critic_targets[k + m], x))[:, 0]
                        for m in range(k)]
                targets.append(rewards[j] + self.gamma * (1 - dones[j]) * th.stack(mins).mean(0))  # Eq. 12
        critic_loss = sum(
            F.mse_loss(run(self.critics[twin * k + j], th.cat([obs[j], actions[j]], dim=-1))[:, 0], targets[j])
            for j in range(k) for twin in (0, 1)
        )  # Eq. 2
        critic_value = step(self.critic_optimizer, critic_loss)
        actor_loss = sum(
            -run(self.critics[j], th.cat([obs[j], run(self.actors[j], obs[j], squash=True)], dim=-1)).mean()
            for j in range(k)
        )  # Eq. 3
        self.critic_optimizer.zero_grad()
        actor_value = step(self.actor_optimizer, actor_loss)
        polyak(self.critics, self.critic_targets, self.tau)
        polyak(self.actors, self.actor_targets, self.tau)
        return critic_value, actor_value


class HighLevelReference:
    """The per-sample off-policy correction (Eq. 11, original and achieved goal), then TD3 (Eq. 1-4)."""

    def __init__(self, model, low_actor):
        high = model.policy.high_level
        self.model, self.low_actor = model, low_actor
        self.actor, self.actor_target = member(high.actor, 0), member(high.actor_target, 0)
        self.critics = [member(high.critic, i) for i in (0, 1)]
        self.critic_targets = [member(high.critic_target, i) for i in (0, 1)]
        self.critic_optimizer = adam(self.critics, model.learning_rate)
        self.actor_optimizer = adam([self.actor], model.actor_learning_rate)

    def corrected(self, data):
        model, bound = self.model, self.model.policy.goal_scale
        goals = []
        for b in range(data.states.shape[0]):
            states, actions, length = data.states[b], data.actions[b], int(data.mask[b].sum())
            positions = states[:, model.goal_indices]
            achieved = positions[length] - positions[0]
            candidates = [th.clamp(data.goals[b] * bound, -bound, bound), th.clamp(achieved, -bound, bound)]
            errors = []
            for goal in candidates:
                error = 0.0
                for i in range(length):
                    g_i = goal + positions[0] - positions[i]  # Eq. 5 along the segment
                    a = run(self.low_actor, th.cat([states[i], g_i])[None], squash=True)[0]
                    error = error + 0.5 * ((actions[i] - a) ** 2).sum()  # Eq. 11
                errors.append(float(error))
            goals.append(candidates[int(np.argmin(errors))] / bound)
        return th.stack(goals)

    def update(self, data):
        gamma, tau = self.model.gamma, self.model.tau
        with th.no_grad():
            goals = self.corrected(data)
            next_goal = run(self.actor_target, data.next_observations, squash=True)
            x = th.cat([data.next_observations, next_goal], dim=-1)
            next_q = th.minimum(run(self.critic_targets[0], x), run(self.critic_targets[1], x))[:, 0]
            target = data.rewards[:, 0] + gamma * (1 - data.dones[:, 0]) * next_q  # Eq. 1
        x = th.cat([data.observations, goals], dim=-1)
        critic_loss = sum(F.mse_loss(run(q, x)[:, 0], target) for q in self.critics)  # Eq. 2
        critic_value = step(self.critic_optimizer, critic_loss)
        actor_loss = -run(self.critics[0], th.cat([data.observations, run(self.actor, data.observations, squash=True)],
                                                  dim=-1)).mean()  # Eq. 3
        self.critic_optimizer.zero_grad()
        actor_value = step(self.actor_optimizer, actor_loss)
        polyak(self.critics, self.critic_targets, tau)
        polyak([self.actor], [self.actor_target], tau)
        return critic_value, actor_value


# ----- the test -----


def filled_model(cls, n_steps=120):
    """A model whose buffers hold ``n_steps`` random steps and that has not been updated yet, in float64."""
    model = cls(PointEnv(), **SETTINGS)
    model.learn(n_steps)
    assert model._n_updates == 0
    model.policy.double()
    return model


def as_double(batch):
    """A buffer's mini-batch (a NamedTuple of tensors) with its floating tensors in float64."""
    return type(batch)(*(x.double() if x is not None and x.is_floating_point() else x for x in batch))


@pytest.mark.parametrize("cls", [HRL2E, HIRO])
def test_fast_path_equals_plain_reference(cls, monkeypatch):
    model = filled_model(cls)
    k, b = model.n_low_level_policies, model.batch_size
    monkeypatch.setattr(correction, "CHUNK_ROWS", 5)  # the correction's 64 rows go in 13 chunks
    np.random.seed(3)
    low_batch = as_double(model.replay_buffer.sample(k * b))
    high_batch = as_double(model.high_level_replay_buffer.sample(b))
    monkeypatch.setattr(model.replay_buffer, "sample", lambda n: low_batch)
    monkeypatch.setattr(model.high_level_replay_buffer, "sample", lambda n: high_batch)
    low = LowLevelReference(model)
    high = HighLevelReference(model, member(model.policy.low_level.actor, model.correction_policy_index))
    per_member = [x.view(k, b, -1) for x in (low_batch.observations, low_batch.actions, low_batch.next_observations)]
    rewards, dones = low_batch.rewards.view(k, b), low_batch.dones.view(k, b)

    for _ in range(2):
        model._n_updates += 1
        logs = model._train_low_level(b)
        critic_loss, actor_loss = low.update(*per_member, rewards, dones)
        assert logs["train/low/critic_loss"] == pytest.approx(critic_loss / k, rel=1e-9)
        assert logs["train/low/actor_loss"] == pytest.approx(actor_loss / k, rel=1e-9)
    ens = model.policy.low_level
    for mlp, members in ((ens.actor, low.actors), (ens.actor_target, low.actor_targets),
                         (ens.critic, low.critics), (ens.critic_target, low.critic_targets)):
        assert_same_weights(mlp, members)

    high.low_actor = member(ens.actor, model.correction_policy_index)  # the correction uses the updated member u
    for _ in range(2):
        logs = model._train_high_level(b)
        critic_loss, actor_loss = high.update(high_batch)
        assert logs["train/high/critic_loss"] == pytest.approx(critic_loss, rel=1e-9)
        assert logs["train/high/actor_loss"] == pytest.approx(actor_loss, rel=1e-9)
    hl = model.policy.high_level
    for mlp, members in ((hl.actor, [high.actor]), (hl.actor_target, [high.actor_target]),
                         (hl.critic, high.critics), (hl.critic_target, high.critic_targets)):
        assert_same_weights(mlp, members)

    if cls is HIRO:
        assert model.policy.gates is None
        return
    rng = np.random.default_rng(0)  # warm-up segments store no gate samples: members 0 and 2 get some, 1 none
    for m in (0, 2, 0, 2, 0):
        model.gate_replay_buffer.add(m, rng.normal(size=model.policy.gates.input_dim), float(rng.normal()))
    samples = as_double(model.gate_replay_buffer.sample(model.gate_batch_size))
    assert samples.valid.tolist() == [True, False, True]
    monkeypatch.setattr(model.gate_replay_buffer, "sample", lambda n: samples)
    gates = [member(model.policy.gates.scorers, g) for g in range(k)]
    optimizer = adam(gates, model.gate_learning_rate)
    for _ in range(2):
        value = model._train_gates()
        losses = [((samples.scores[g] - run(gates[g], samples.inputs[g])) ** 2).mean()
                  for g in range(k) if samples.valid[g]]  # Eq. 15
        expected = step(optimizer, sum(losses)) / len(losses)
        assert value == pytest.approx(expected, rel=1e-9)
    assert_same_weights(model.policy.gates.scorers, gates)
