"""Component speed-ups, vectorized vs naive, side by side in one run at each torch thread count.

Run: ``python benchmarks/components.py [--iters 100] [--repeats 5] [--threads 1 2]``.

(a) The low-level ensemble update: ``HRL2E._train_low_level`` (K = 3 stacked members, 300-300,
    batch 100 per member, TD3 with the Eq. 12 ``member_action`` target, delayed actor update) on a
    filled buffer, against ``NaiveEnsemble`` below: the same update written as a Python loop over K
    separate ``nn.Sequential`` actors and twin critics with one Adam per network. Both get their
    K x B samples from one ``ReplayBuffer.sample`` call, so the ratio measures the networks'
    arrangement, not the sampling. Goal: >= 1.2x faster at 1 thread, >= 1.5x at 2.
(b) The off-policy correction (Eq. 10/11, 10 candidates, c = 10, batch 100): the batched
    ``off_policy_correction`` (one actor forward over B x 10 x c inputs) against
    ``naive_correction``: for each of the B samples, a loop over its candidates, one actor forward
    over the c steps each. Goal: >= 1.4x faster at 1 thread, >= 2x at 2.
(c) The cost of the authors' member order: ``_train_low_level`` with ``ensemble_update="sequential"``
    against ``"simultaneous"``, both with ``policy_delay=1`` (the paper preset's; the order only
    matters on updates that soft-update the targets). No goal: it prints what the option costs.

Timings alternate vectorized and naive ``--repeats`` times; each reported time is the median per
call. Before timing, both pairs are checked to compute the same thing (see ``check_*``).
"""

from __future__ import annotations

import argparse
import copy
import os
import statistics
import time
from collections.abc import Callable

import numpy as np
import torch as th
from stable_baselines3.common.utils import polyak_update
from torch import nn

from sb3_hrl2e import HRL2E
from sb3_hrl2e.common.correction import off_policy_correction, sample_candidate_goals
from sb3_hrl2e.common.wrappers import make_goal_conditioned_env

K, BATCH, NET_ARCH, C, N_CANDIDATES = 3, 100, [300, 300], 10, 10
GOALS = {("ensemble update", 1): 1.2, ("ensemble update", 2): 1.5, ("correction", 1): 1.4, ("correction", 2): 2.0}


# ----- (a) the naive baseline of the ensemble update -----


def mlp(in_dim: int, out_dim: int, squash: bool = False) -> nn.Sequential:
    layers, size = [], in_dim
    for width in NET_ARCH:
        layers += [nn.Linear(size, width), nn.ReLU()]
        size = width
    layers.append(nn.Linear(size, out_dim))
    if squash:
        layers.append(nn.Tanh())
    return nn.Sequential(*layers)


class NaiveEnsemble:
    """NAIVE BASELINE (for comparison only): K TD3 members as separate modules, updated one by one.

    Member k: ``actors[k]``, twin critics ``q1[k]``, ``q2[k]``, their targets, an Adam on the actor
    and an Adam on both critics (as SB3's TD3). ``update`` does exactly what
    ``HRL2E._train_low_level`` does with ``ensemble_target="member_action"``: Eq. 12 target of
    member j = mean over all K members' target ``min(Q1, Q2)`` at member j's smoothed target
    action on member j's batch (K x K target evaluations), Eq. 2 critic losses, every
    ``policy_delay`` updates the Eq. 3 actor losses and the Polyak updates (Eq. 4).
    """

    def __init__(self, model: HRL2E):
        self.model = model
        obs_dim = model.state_dim + len(model.goal_indices)
        act_dim = model.action_space.shape[0]
        self.actors = [mlp(obs_dim, act_dim, squash=True) for _ in range(K)]
        self.q1 = [mlp(obs_dim + act_dim, 1) for _ in range(K)]
        self.q2 = [mlp(obs_dim + act_dim, 1) for _ in range(K)]
        self.copy_from(model)
        self.actor_opts = [th.optim.Adam(a.parameters(), lr=1e-4) for a in self.actors]
        self.critic_opts = [th.optim.Adam([*q1.parameters(), *q2.parameters()], lr=1e-3) for q1, q2 in zip(self.q1, self.q2)]
        self.n_updates = 0

    def copy_from(self, model: HRL2E) -> None:
        """Load the weights of the vectorized ensemble (``weight`` (K, in, out) -> ``nn.Linear`` (out, in))."""
        policy = model.policy
        with th.no_grad():
            for k in range(K):
                for net, vec, member in ((self.actors[k], policy.low_level.actor, k), (self.q1[k], policy.low_level.critic, k),
                                         (self.q2[k], policy.low_level.critic, K + k)):
                    linears = [m for m in net if isinstance(m, nn.Linear)]
                    for linear, layer in zip(linears, vec.layers):
                        linear.weight.copy_(layer.weight[member].T)
                        linear.bias.copy_(layer.bias[member, 0])
        self.actors_t = [copy.deepcopy(m).requires_grad_(False) for m in self.actors]
        self.q1_t = [copy.deepcopy(m).requires_grad_(False) for m in self.q1]
        self.q2_t = [copy.deepcopy(m).requires_grad_(False) for m in self.q2]

    def targets(self, next_obs: th.Tensor, rewards: th.Tensor, dones: th.Tensor) -> list[th.Tensor]:
        m = self.model
        targets = []
        with th.no_grad():
            for j in range(K):
                next_action = self.actors_t[j](next_obs[j])
                noise = (th.randn_like(next_action) * m.low_level_target_policy_noise).clamp(
                    -m.low_level_target_noise_clip, m.low_level_target_noise_clip)
                sa = th.cat([next_obs[j], (next_action + noise).clamp(-1, 1)], dim=-1)
                min_q = [th.min(self.q1_t[k](sa), self.q2_t[k](sa)).squeeze(-1) for k in range(K)]
                targets.append(rewards[j] + (1 - dones[j]) * m.gamma * th.stack(min_q).mean(dim=0))  # Eq. 12
        return targets

    def update(self) -> float:
        """One update of all K members; returns the summed critic loss."""
        self.n_updates += 1
        obs, actions, next_obs, rewards, dones = self.model._low_level_batch(BATCH)  # (K, B, .)
        targets = self.targets(next_obs, rewards, dones)
        total = 0.0
        for j in range(K):
            sa = th.cat([obs[j], actions[j]], dim=-1)
            loss = ((self.q1[j](sa).squeeze(-1) - targets[j]) ** 2).mean() + ((self.q2[j](sa).squeeze(-1) - targets[j]) ** 2).mean()
            self.critic_opts[j].zero_grad()
            loss.backward()
            self.critic_opts[j].step()
            total += loss.item()
        if self.n_updates % self.model.policy_delay == 0:
            for j in range(K):
                actor_loss = -self.q1[j](th.cat([obs[j], self.actors[j](obs[j])], dim=-1)).mean()
                self.actor_opts[j].zero_grad()
                actor_loss.backward()
                self.actor_opts[j].step()
                tau = self.model.tau
                polyak_update([*self.q1[j].parameters(), *self.q2[j].parameters()],
                              [*self.q1_t[j].parameters(), *self.q2_t[j].parameters()], tau)
                polyak_update(self.actors[j].parameters(), self.actors_t[j].parameters(), tau)
        return total


def filled_model(n: int = 20_000, seed: int = 0, **kwargs) -> HRL2E:
    """An HRL2E (K = 3, 300-300, batch 100, ``kwargs`` on top) on AntMaze whose low-level buffer
    holds ``n`` random transitions."""
    model = HRL2E(make_goal_conditioned_env("AntMaze"), n_low_level_policies=K, batch_size=BATCH,
                  policy_kwargs=dict(net_arch=NET_ARCH), buffer_size=n, seed=seed, device="cpu", **kwargs)
    buffer, rng = model.replay_buffer, np.random.default_rng(seed)
    buffer.observations[:] = rng.normal(size=buffer.observations.shape)
    buffer.next_observations[:] = rng.normal(size=buffer.next_observations.shape)
    buffer.actions[:] = rng.uniform(-1, 1, size=buffer.actions.shape)
    buffer.rewards[:] = -rng.uniform(0, 10, size=buffer.rewards.shape)
    buffer.dones[:] = rng.random(buffer.dones.shape) < 0.01
    buffer.full = True
    model.policy.set_training_mode(True)
    return model


def vectorized_update(model: HRL2E) -> Callable[[], object]:
    def step():
        model._n_updates += 1
        return model._train_low_level(BATCH)
    return step


def check_ensemble(model: HRL2E) -> float:
    """Both updates on the same batch and weights, smoothing noise off: largest relative difference
    of the critic loss (should be ~1e-6)."""
    naive = NaiveEnsemble(model)
    batch = model._low_level_batch(BATCH)
    original, noise = model._low_level_batch, model.low_level_target_policy_noise
    model._low_level_batch = lambda _: batch
    model.low_level_target_policy_noise = 0.0
    try:
        naive_loss = naive.update() / K
        model._n_updates = 1  # no actor step: the critic loss is read before any parameter changes
        vector_loss = model._train_low_level(BATCH)["train/low/critic_loss"]
    finally:
        model._low_level_batch, model.low_level_target_policy_noise = original, noise
    return abs(naive_loss - vector_loss) / abs(vector_loss)


# ----- (b) the off-policy correction -----


def naive_correction(actor, states, actions, mask, goals, goal_indices, bound, n_candidates=N_CANDIDATES) -> th.Tensor:
    """NAIVE BASELINE (for comparison only): Eq. 11 one sample at a time, one actor forward per
    candidate (over the segment's c steps). Same candidates and goal transition as
    ``off_policy_correction``. Returns the corrected goals (B, G)."""
    batch, c, _ = actions.shape
    out = []
    for b in range(batch):
        positions = states[b][:, goal_indices]  # (c + 1, G)
        length = int(mask[b].sum())
        candidates = sample_candidate_goals(goals[b:b + 1], positions[length:length + 1] - positions[:1], bound, n_candidates)[0]
        best, best_error = None, float("inf")
        for candidate in candidates:
            goal_seq = candidate + positions[:1] - positions[:c]  # Eq. 5 along the segment
            predicted = actor(th.cat([states[b, :c], goal_seq], dim=-1))  # (c, A)
            error = float((0.5 * ((actions[b] - predicted) ** 2).sum(dim=-1) * mask[b]).sum())  # Eq. 11
            if error < best_error:
                best, best_error = candidate, error
        out.append(best)
    return th.stack(out)


def correction_inputs(model: HRL2E, seed: int = 0):
    """A mini-batch of 100 random segments of c = 10 steps (the last 10% one step shorter)."""
    g = th.Generator().manual_seed(seed)
    states = th.randn(BATCH, C + 1, model.state_dim, generator=g)
    actions = th.rand(BATCH, C, model.action_space.shape[0], generator=g) * 2 - 1
    mask = th.ones(BATCH, C, dtype=th.bool)
    mask[-BATCH // 10:, -1] = False
    bound = model.policy.goal_scale
    goals = (th.rand(BATCH, len(model.goal_indices), generator=g) * 2 - 1) * bound
    policy = model.policy
    actor = lambda x: policy.low_level.actor(x, members=slice(0, 1))[0]
    return actor, states, actions, mask, goals, model.goal_indices, bound


def check_correction(model: HRL2E) -> bool:
    """With 2 candidates (original goal, achieved displacement: no random draws) both pick the same goals."""
    args = correction_inputs(model)
    with th.no_grad():
        batched = off_policy_correction(*args, n_candidates=2).goals
        naive = naive_correction(*args, n_candidates=2)
    return bool(th.allclose(batched, naive))


# ----- timing -----


def median_times(fns: dict[str, Callable[[], object]], iters: int, repeats: int) -> dict[str, float]:
    """Median seconds per call of each function, the functions alternating ``repeats`` times."""
    samples: dict[str, list[float]] = {name: [] for name in fns}
    for fn in fns.values():
        for _ in range(max(1, iters // 10)):
            fn()
    for _ in range(repeats):
        for name, fn in fns.items():
            start = time.perf_counter()
            for _ in range(iters):
                fn()
            samples[name].append((time.perf_counter() - start) / iters)
    return {name: statistics.median(values) for name, values in samples.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--iters", type=int, default=100, help="calls per timing (correction: a tenth of it)")
    parser.add_argument("--repeats", type=int, default=5, help="alternating timings per function")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="torch thread counts")
    args = parser.parse_args()

    model = filled_model()
    print(f"torch {th.__version__}; K={K}, nets {NET_ARCH}, batch {BATCH} per member, c={C}, {N_CANDIDATES} candidates")
    print(f"check (a): naive and vectorized critic loss on the same batch differ by {check_ensemble(model):.1e} (relative)")
    print(f"check (b): naive and batched correction pick the same goals (2 candidates): {check_correction(model)}\n")

    naive = NaiveEnsemble(model)
    inputs = correction_inputs(model)
    orders = {update: vectorized_update(filled_model(policy_delay=1, ensemble_update=update)) for update in ("simultaneous", "sequential")}

    def batched_corr():
        with th.no_grad():
            return off_policy_correction(*inputs, n_candidates=N_CANDIDATES)

    def naive_corr():
        with th.no_grad():
            return naive_correction(*inputs, n_candidates=N_CANDIDATES)

    print(f"{'threads':>7} {'component':<16} {'vectorized':>11} {'naive':>10} {'speed-up':>9} {'goal':>7}", flush=True)
    for threads in args.threads:
        th.set_num_threads(threads)
        ens = median_times({"vectorized": vectorized_update(model), "naive": naive.update}, args.iters, args.repeats)
        corr = median_times({"vectorized": batched_corr, "naive": naive_corr}, max(1, args.iters // 10), args.repeats)
        for name, times in (("ensemble update", ens), ("correction", corr)):
            ratio = times["naive"] / times["vectorized"]
            goal = GOALS.get((name, threads))
            verdict = "" if goal is None else ("pass" if ratio >= goal else "FAIL")
            goal_text = "" if goal is None else f">={goal:.1f}x"
            print(f"{threads:>7} {name:<16} {times['vectorized'] * 1e3:>8.2f} ms {times['naive'] * 1e3:>7.2f} ms "
                  f"{ratio:>8.2f}x {goal_text:>7} {verdict}", flush=True)
        order = median_times(orders, args.iters, args.repeats)
        print(f"{threads:>7} {'member order':<16} {order['simultaneous'] * 1e3:>8.2f} ms {order['sequential'] * 1e3:>7.2f} ms "
              f"{order['sequential'] / order['simultaneous']:>8.2f}x the cost of the simultaneous update (sequential: the authors' order)",
              flush=True)
        print(f"{'':>7} 1-min load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs", flush=True)


if __name__ == "__main__":
    main()
