"""Differential check: HRL2E updates computed by our code and by the HRL2E authors' own functions,
from the same weights on the same mini-batches with the same random draws.

The authors' code is github qin-you/HRL2E at commit 8bc8424 ("gate0.5"); its five files are
extracted into a folder (``git archive 8bc8424 hiro.py utils.py network.py experience_buffer.py
ensemble.py``) and imported from there at run time, never copied. Their ``wandb``, ``gym`` and
mujoco-py maze imports are replaced by empty modules: the functions used here never touch them.

What is compared, per update (our paper preset, ``zoo_configs/hrl2e.yml`` entry
``hrl2e/AntMazeHRL2E-v0``, against their ``train_param_hiro.csv`` row 3 settings):

- the low level: ``Ensemble_utils.en_update`` (ensemble.py) against ``HRL2E._train_low_level``,
  every member with its own mini-batch, as theirs samples;
- the high level with its off-policy correction: ``step_update_h`` (hiro.py, through
  ``correction_before_train`` with member 0's target actor) against ``HRL2E._train_high_level``;
- the Gates: ``step_update_gate`` (hiro.py) against ``HRL2E._train_gates``.

Each update runs all three (their cadence, c and 3c steps, is the algorithm's schedule, not its
arithmetic). Mini-batches are drawn by this script from pools of real env transitions (random
actions on the env, random goals) and handed to both codes. The random parts are fed the same
draws: target-smoothing noise (their ``np.random.normal`` in ``en_update`` and ``step_update_h``,
our ``smoothed``) and the correction's 8 Gaussian candidates per sample (their
``off_policy_correction``, our ``_gaussian_samples``). ``--tau 0`` freezes every target network in
both codes, which takes away the one difference in order: their members are updated one after
another, and member j's soft-updated target already enters member j+1's Eq. 12 target;
``--ensemble-update sequential`` gives our HRL2E that order. ``--float64`` runs both codes in
float64, where rounding differences no longer grow into visible ones.

Reported per parameter tensor: the largest absolute difference and the relative difference
``max|ours - theirs| / max|theirs|``, after the first update and after ``--updates``; the losses
of both; and the member (Gates' argmax, Eq. 13) and goal (high-level actor) each picks for the
same states with noise off. Not run by CI::

    python scripts/differential_check.py --authors-dir /tmp/authors --updates 100 --out docs/differential_check.md
"""

from __future__ import annotations

import argparse
import copy
import importlib
import sys
import types
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import torch as th
from stable_baselines3.common.type_aliases import ReplayBufferSamples

import sb3_hrl2e.common.correction as our_correction
import sb3_hrl2e.hrl2e.policies as our_policies
from sb3_hrl2e.common.buffers import GateSamples, HighLevelSamples
from sb3_hrl2e.common.goals import goal_transition, intrinsic_reward, projected_displacement
from sb3_hrl2e.zoo.register import build_model, config_path, entry_for, load_config

ENV_ID = "hrl2e/AntMazeHRL2E-v0"
FINDING = 1e-5  # a relative difference above this is a finding (issue 39)


# ----- their code, imported at run time -----

def import_authors(folder: Path) -> dict[str, types.ModuleType]:
    """Import their ``network``, ``ensemble``, ``hiro`` and ``utils`` from ``folder``, with the
    modules their files import for logging and for their mujoco-py maze replaced by empty ones."""
    for name in ("hiro.py", "network.py", "ensemble.py", "utils.py", "experience_buffer.py"):
        if not (folder / name).is_file():
            raise SystemExit(f"{folder} has no {name}: extract github qin-you/HRL2E at 8bc8424 there (see this script's docstring)")
    wandb = types.ModuleType("wandb")
    wandb.log = wandb.init = lambda *a, **k: None
    maze = types.ModuleType("environments.create_maze_env")
    maze.create_maze_env = None
    sys.modules.update({"wandb": wandb, "gym": types.ModuleType("gym"), "environments": types.ModuleType("environments"),
                        "environments.create_maze_env": maze})
    sys.path.insert(0, str(folder))
    return {name: importlib.import_module(name) for name in ("network", "ensemble", "hiro", "utils")}


class SharedDraws:
    """Standard-normal draws handed out in order to both codes: ``push`` one array per random
    call, in the order the call happens; ``pop`` the next one."""

    def __init__(self) -> None:
        self.queue: list[np.ndarray] = []

    def push(self, *arrays: np.ndarray) -> None:
        self.queue.extend(arrays)

    def pop(self, shape: tuple[int, ...]) -> np.ndarray:
        z = self.queue.pop(0)
        if z.shape != shape:
            raise RuntimeError(f"draw of shape {z.shape} where {shape} was asked: the two codes' orders differ")
        return z


class NumpyWithDraws(types.ModuleType):
    """Stands in for ``numpy`` inside one of their modules: ``np.random.normal(loc, scale, size)``
    returns ``loc + scale * z`` with ``z`` from the shared draws; everything else is numpy's."""

    def __init__(self, draws: SharedDraws):
        super().__init__("numpy")
        outer = self

        class Random(types.ModuleType):
            def normal(self, loc: Any = 0.0, scale: Any = 1.0, size: Any = None) -> np.ndarray:
                shape = (size,) if isinstance(size, int) else tuple(size)
                return np.asarray(loc, dtype=np.float64) + np.asarray(scale, dtype=np.float64) * outer.draws.pop(shape)

            def __getattr__(self, name: str) -> Any:
                return getattr(np.random, name)

        self.draws = draws
        self.random = Random("numpy.random")

    def __getattr__(self, name: str) -> Any:
        return getattr(np, name)


class QueueBuffer:
    """Their buffers' ``sample(batch_size)``: returns the prepared batches in order."""

    def __init__(self) -> None:
        self.batches: list[tuple[th.Tensor, ...]] = []

    def sample(self, batch_size: int) -> tuple[th.Tensor, ...]:
        return self.batches.pop(0)


def their_params(batch_size: int, tau: float, max_action: float, goal_bound: list[float], action_dim: int, goal_dim: int) -> Any:
    """Their ``ParamDict`` with ``train_param_hiro.csv`` row 3's policy settings."""
    from utils import ParamDict  # their utils, imported by import_authors

    policy = ParamDict(c=10, policy_noise_scale=0.2, policy_noise_std=1.0, policy_noise_clip=0.5, max_action=max_action,
                       max_goal=goal_bound, discount=0.99, policy_freq=1, tau=tau, actor_lr=1e-4, critic_lr=1e-3,
                       reward_scal_l=1.0, reward_scal_h=0.1, batch_size=batch_size)
    return ParamDict(policy_params=policy, action_dim=action_dim, goal_dim=goal_dim, use_cuda=False)


# ----- weights: ours -> theirs -----

def linear_layers(sequential: th.nn.Sequential) -> list[th.nn.Linear]:
    return [m for m in sequential if isinstance(m, th.nn.Linear)]


def tensor_pairs(model: Any, theirs: dict[str, Any]) -> Iterator[tuple[str, th.Tensor, Callable[[], th.Tensor]]]:
    """Every one of their parameter tensors with a name and a function giving our matching tensor
    in their layout (``nn.Linear``: weight (out, in), bias (out,)); targets included."""
    policy, k = model.policy, model.n_low_level_policies

    def stacked(net: Any, member: int) -> list[tuple[str, Callable[[], th.Tensor]]]:
        out = []
        for i, layer in enumerate(net.layers):
            out.append((f"{i}.weight", lambda layer=layer: layer.weight[member].T))
            out.append((f"{i}.bias", lambda layer=layer: layer.bias[member, 0]))
        return out

    def pair(name: str, their_seq: th.nn.Sequential, ours: list[tuple[str, Callable[[], th.Tensor]]]):
        flat = [p for lin in linear_layers(their_seq) for p in (lin.weight, lin.bias)]
        for tensor, (suffix, get) in zip(flat, ours):
            yield f"{name}.{suffix}", tensor, get

    for m, agent in enumerate(theirs["agents"]):
        for role, ours_actor, ours_critic in (("", policy.low_level.actor, policy.low_level.critic),
                                              ("target ", policy.low_level.actor_target, policy.low_level.critic_target)):
            kind = "_target_l" if role else "_eval_l"
            yield from pair(f"low {role}actor[{m}]", agent["actor" + kind].fc, stacked(ours_actor, m))
            yield from pair(f"low {role}critic[{m}].q1", agent["critic" + kind].fc1, stacked(ours_critic, m))
            yield from pair(f"low {role}critic[{m}].q2", agent["critic" + kind].fc2, stacked(ours_critic, k + m))
    high = policy.high_level
    for role, actor, critic, their_actor, their_critic in (
        ("", high.actor, high.critic, theirs["actor_h"], theirs["critic_h"]),
        ("target ", high.actor_target, high.critic_target, theirs["actor_target_h"], theirs["critic_target_h"]),
    ):
        yield from pair(f"high {role}actor", their_actor.fc, stacked(actor, 0))
        yield from pair(f"high {role}critic.q1", their_critic.fc1, stacked(critic, 0))
        yield from pair(f"high {role}critic.q2", their_critic.fc2, stacked(critic, 1))
    for m, gate in enumerate(theirs["gates"]):
        yield from pair(f"gate[{m}]", gate["gate_net"].fc, stacked(policy.gates.scorers, m))


def build_theirs(modules: dict[str, types.ModuleType], model: Any, params: Any) -> dict[str, Any]:
    """Their networks and Adam optimizers (as ``create_en_agents`` / ``create_rl_components``
    build them), with our model's weights copied in."""
    net = modules["network"]
    s, g, a = model.state_dim, len(model.goal_indices), model.action_space.shape[0]
    pp = params.policy_params
    agents = []
    for _ in range(model.n_low_level_policies):
        actor, critic = net.ActorLow(s, g, a, pp.max_action), net.CriticLow(s, g, a)
        agents.append({"actor_eval_l": actor, "actor_target_l": copy.deepcopy(actor),
                       "actor_optimizer_l": th.optim.Adam(actor.parameters(), lr=pp.actor_lr),
                       "critic_eval_l": critic, "critic_target_l": copy.deepcopy(critic),
                       "critic_optimizer_l": th.optim.Adam(critic.parameters(), lr=pp.critic_lr)})
    actor_h, critic_h = net.ActorHigh(s, g, pp.max_goal, "cpu"), net.CriticHigh(s, g)
    gates = []
    for _ in range(model.n_low_level_policies):
        gate = net.Gate(g + g, 1)
        gates.append({"gate_net": gate, "gate_optimizer": th.optim.Adam(gate.parameters(), lr=pp.actor_lr), "gate_buffer": QueueBuffer()})
    theirs = {"agents": agents, "actor_h": actor_h, "critic_h": critic_h, "actor_target_h": copy.deepcopy(actor_h),
              "critic_target_h": copy.deepcopy(critic_h), "gates": gates,
              "actor_optimizer_h": th.optim.Adam(actor_h.parameters(), lr=pp.actor_lr),
              "critic_optimizer_h": th.optim.Adam(critic_h.parameters(), lr=pp.critic_lr)}
    with th.no_grad():
        for _, tensor, get in tensor_pairs(model, theirs):
            tensor.copy_(get())
    return theirs


def differences(model: Any, theirs: dict[str, Any]) -> list[tuple[str, float, float]]:
    """(name, max abs difference, max abs difference / max |theirs|) per tensor."""
    rows = []
    with th.no_grad():
        for name, tensor, get in tensor_pairs(model, theirs):
            diff = (get() - tensor).abs().max().item()
            rows.append((name, diff, diff / max(tensor.abs().max().item(), 1e-30)))
    return rows


# ----- data: real env transitions, random goals -----

def collect_pools(model: Any, n_steps: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """States of ``n_steps`` random-action steps on the model's env (episodes cut every 500 steps),
    with the actions (env units), a random goal per step and per segment start, segment rewards
    and gate samples."""
    env = model.get_env()
    env.seed(int(rng.integers(1 << 31)))
    obs = env.reset()
    low = model.action_space.low
    states, actions, starts = [obs[0].copy()], [], []
    for t in range(n_steps):
        action = rng.uniform(-1, 1, size=(1, low.shape[0])).astype(np.float32)
        obs, _, done, _ = env.step(model.policy.unscale_action(action))
        if t % 500 == 499 or done[0]:
            obs = env.reset()
            starts.append(len(states))
        states.append(obs[0].copy())
        actions.append(action[0])
    states = np.asarray(states, dtype=np.float32)
    actions = np.asarray(actions, dtype=np.float32)
    broken = np.zeros(len(states), dtype=bool)
    broken[starts] = True  # state t+1 is a fresh reset: no transition t -> t+1
    return {"states": states, "actions": actions, "valid": ~broken[1:], "bound": np.asarray(model.goal_bound, dtype=np.float32)}


def as_default_dtype(x: np.ndarray) -> th.Tensor:
    """A float32 array as a tensor of torch's default dtype (float64 with ``--float64``)."""
    return th.as_tensor(np.asarray(x, dtype=np.float32), dtype=th.get_default_dtype())


class Batches:
    """The same mini-batches in both codes' formats, drawn from the pools with the script's RNG."""

    def __init__(self, pools: dict[str, np.ndarray], model: Any, rng: np.random.Generator, batch_size: int):
        self.p, self.model, self.rng, self.b = pools, model, rng, batch_size
        self.gi = model.goal_indices
        self.c, self.k = model.c, model.n_low_level_policies
        self.max_action = float(model.action_space.high[0])
        steps = np.flatnonzero(pools["valid"])
        self.low_steps = steps
        self.segment_starts = np.array([t for t in steps if t + self.c < len(pools["valid"]) and pools["valid"][t:t + self.c].all()])

    def goals(self, n: int) -> np.ndarray:
        return np.clip(self.rng.normal(size=(n, len(self.gi))) * self.p["bound"] * 0.5, -self.p["bound"], self.p["bound"]).astype(np.float32)

    def low(self) -> tuple[list[tuple[th.Tensor, ...]], ReplayBufferSamples]:
        """K batches of low-level transitions: theirs (one tuple per member), ours (K*B rows)."""
        idx = self.rng.choice(self.low_steps, size=(self.k, self.b))
        s, s2 = self.p["states"][idx], self.p["states"][idx + 1]
        a = self.p["actions"][idx]
        g = self.goals(self.k * self.b).reshape(self.k, self.b, -1)
        pos, pos2 = s[..., self.gi], s2[..., self.gi]
        g2 = goal_transition(pos, g, pos2).astype(np.float32)  # Eq. 5
        r = intrinsic_reward(pos, g, pos2).astype(np.float32)[..., None]  # Eq. 8
        d = (np.linalg.norm(g, axis=-1) <= 1.5).astype(np.float32)[..., None]  # their done_judge_low
        t = as_default_dtype
        theirs = [(t(s[m]), t(g[m]), t(a[m]) * self.max_action, t(r[m]), t(s2[m]), t(g2[m]), t(d[m]), th.ones(self.b, self.k))
                  for m in range(self.k)]
        flat = lambda x: t(x.reshape(self.k * self.b, -1))  # noqa: E731
        ours = ReplayBufferSamples(flat(np.concatenate([s, g], -1)), flat(a), flat(np.concatenate([s2, g2], -1)), flat(d), flat(r))
        return theirs, ours

    def high(self) -> tuple[tuple[th.Tensor, ...], HighLevelSamples]:
        """One batch of high-level transitions (segments of c steps), theirs and ours."""
        idx = self.rng.choice(self.segment_starts, size=self.b)
        seq = self.p["states"][idx[:, None] + np.arange(self.c + 1)]  # (B, c + 1, S)
        acts = self.p["actions"][idx[:, None] + np.arange(self.c)]  # (B, c, A) normalised
        g = self.goals(self.b)
        reward = self.rng.normal(-200.0, 50.0, size=(self.b, 1)).astype(np.float32)  # a sum of c env rewards
        done = (self.rng.random((self.b, 1)) < 0.05).astype(np.float32)
        t = as_default_dtype
        # unit changes in torch's dtype, as each code makes them (float32 rounding would differ)
        theirs = (t(seq[:, 0]), t(g), t(reward), t(seq[:, -1]), t(done), t(seq[:, :-1]), t(acts) * self.max_action)
        ours = HighLevelSamples(t(seq[:, 0]), t(g) / t(self.p["bound"]), 0.1 * t(reward), t(seq[:, -1]), t(done), t(seq), t(acts),
                                th.ones(self.b, self.c, dtype=th.bool))
        return theirs, ours

    def gates(self) -> tuple[list[tuple[th.Tensor, th.Tensor]], GateSamples]:
        """B gate samples per member: input (f(s), g) and the authors' label (d cos)."""
        idx = self.rng.choice(self.segment_starts, size=(self.k, self.b))
        pos, end = self.p["states"][idx][..., self.gi], self.p["states"][idx + self.c][..., self.gi]
        g = self.goals(self.k * self.b).reshape(self.k, self.b, -1)
        x = np.concatenate([pos, g], -1).astype(np.float32)
        y = projected_displacement(pos, g, end).astype(np.float32)[..., None]
        t = as_default_dtype
        return [(t(x[m]), t(y[m])) for m in range(self.k)], GateSamples(t(x), t(y), th.ones(self.k, dtype=th.bool))


# ----- one update in both codes -----

def patch_our_draws(draws: SharedDraws) -> None:
    """Our target smoothing and correction samples take the shared draws (same order as theirs)."""

    def smoothed(actions: th.Tensor, noise_std: float, noise_clip: float, draw: str = "per_sample") -> th.Tensor:
        shape = (*actions.shape[:-2], 1, actions.shape[-1])  # per_batch, the preset's draw
        z = as_default_dtype(draws.pop(shape))
        return (actions + (z * noise_std).clamp(-noise_clip, noise_clip)).clamp(-1, 1)

    def gaussian_samples(mean: th.Tensor, bound: th.Tensor, n: int) -> th.Tensor:
        z = as_default_dtype(draws.pop((mean.shape[0], n, mean.shape[2])))
        return th.maximum(th.minimum(mean + 0.5 * bound * z, bound), -bound)

    our_policies.smoothed = smoothed
    our_correction._gaussian_samples = gaussian_samples


def one_update(model: Any, theirs: dict[str, Any], modules: dict[str, types.ModuleType], params: Any, batches: Batches,
               draws_ours: SharedDraws, draws_theirs: SharedDraws, rng: np.random.Generator, total_it: list[int]) -> dict[str, float]:
    """Low level, high level and Gates, each once, in both codes; returns both codes' losses."""
    k, a_dim, g_dim, b = model.n_low_level_policies, model.action_space.shape[0], len(model.goal_indices), batches.b
    logs: dict[str, float] = {}
    # low level: member m's smoothing draw, in member order
    low_theirs, low_ours = batches.low()
    z_low = rng.standard_normal((k, 1, a_dim))
    draws_theirs.push(*[z_low[m, 0] for m in range(k)])
    draws_ours.push(*([z_low[m:m + 1] for m in range(k)] if model.ensemble_update == "sequential" else [z_low]))
    buffer = QueueBuffer()
    buffer.batches = low_theirs
    _, critic_l, actor_l = modules["ensemble"].Ensemble_utils.en_update(None, buffer, b, total_it, params, theirs["agents"])
    model.replay_buffer.sample = lambda n: low_ours
    model._n_updates += 1
    ours = model._train_low_level(b)
    logs.update({"low critic loss: theirs": critic_l.item(), "low critic loss: ours": ours["train/low/critic_loss"],
                 "low actor loss: theirs": actor_l.item(), "low actor loss: ours": ours["train/low/actor_loss"]})
    # high level: B x 8 correction candidates (sample-major), then the smoothing draw
    high_theirs, high_ours = batches.high()
    z_corr, z_high = rng.standard_normal((b, 8, g_dim)), rng.standard_normal((1, g_dim))
    draws_theirs.push(*[z_corr[i, j] for i in range(b) for j in range(8)], z_high[0])
    draws_ours.push(z_corr, z_high)
    buffer.batches = [high_theirs]
    critic_h, actor_h = modules["hiro"].step_update_h(
        buffer, b, total_it, theirs["actor_h"], theirs["actor_target_h"], theirs["critic_h"], theirs["critic_target_h"],
        theirs["critic_optimizer_h"], theirs["actor_optimizer_h"], theirs["agents"][0]["actor_target_l"], params)[1:]
    model.high_level_replay_buffer.sample = lambda n: high_ours
    ours = model._train_high_level(b)
    logs.update({"high critic loss: theirs": critic_h.item(), "high critic loss: ours": ours["train/high/critic_loss"],
                 "high actor loss: theirs": actor_h.item(), "high actor loss: ours": ours["train/high/actor_loss"]})
    # Gates
    gate_theirs, gate_ours = batches.gates()
    for gate, batch in zip(theirs["gates"], gate_theirs):
        gate["gate_buffer"].batches = [batch]
    logs["gate loss: theirs"] = modules["hiro"].step_update_gate(theirs["gates"], b, total_it, 0, params)[0]
    model.gate_replay_buffer.sample = lambda n: gate_ours
    logs["gate loss: ours"] = model._train_gates()
    if draws_ours.queue or draws_theirs.queue:
        raise RuntimeError("a code left shared draws unused: the two codes' random calls differ")
    return logs


def picks(model: Any, theirs: dict[str, Any], modules: dict[str, types.ModuleType], states: np.ndarray,
          goals: np.ndarray) -> dict[str, float]:
    """Members (Eq. 13, epsilon 0) and goals (high-level actor, no noise) picked by both codes."""
    en = modules["ensemble"].Ensemble_utils()
    g_dim = len(model.goal_indices)
    their_members = []
    states, goals = as_default_dtype(states), as_default_dtype(goals)
    for s, g in zip(states, goals):
        en.en_pick_action(s[None], g[None], theirs["agents"], None, True, None, g_dim,
                          epsilon=0, gates=theirs["gates"], option="gate", gate_pretrain_steps=float("inf"))
        their_members.append(en.cur_agent_ind)
    with th.no_grad():
        ours = model.policy.select_member(states, goals).numpy()
        their_goals = theirs["actor_h"](states).numpy()
        our_goals = (model.policy.high_level.act(states) * model.policy.goal_scale).numpy()
    return {"states": len(states), "members differing": int((np.asarray(their_members) != ours).sum()),
            "goal max abs difference": float(np.abs(their_goals - our_goals).max()),
            "goal max |theirs|": float(np.abs(their_goals).max())}


# ----- report -----

def table(rows: list[tuple[str, float, float]], later: list[tuple[str, float, float]]) -> list[str]:
    out = ["| tensor | after 1: max abs | after 1: rel | after N: max abs | after N: rel |", "|---|---|---|---|---|"]
    for (name, a1, r1), (_, an, rn) in zip(rows, later):
        flag = " **>1e-5**" if rn > FINDING else ""
        out.append(f"| {name} | {a1:.2e} | {r1:.2e} | {an:.2e} | {rn:.2e}{flag} |")
    return out


def run(args: argparse.Namespace) -> list[str]:
    modules = import_authors(Path(args.authors_dir))
    th.manual_seed(args.seed)
    th.set_num_threads(1)
    if args.float64:
        th.set_default_dtype(th.float64)
    entry = entry_for(load_config(config_path("hrl2e")), ENV_ID)
    model = build_model("hrl2e", ENV_ID, entry, init_seed=args.seed, tau=args.tau, ensemble_update=args.ensemble_update)
    rng = np.random.default_rng(args.seed)
    params = their_params(args.batch_size, args.tau, float(model.action_space.high[0]), list(model.goal_bound),
                          model.action_space.shape[0], len(model.goal_indices))
    theirs = build_theirs(modules, model, params)
    pools = collect_pools(model, args.env_steps, rng)
    batches = Batches(pools, model, rng, args.batch_size)
    draws_ours, draws_theirs = SharedDraws(), SharedDraws()
    patch_our_draws(draws_ours)
    for name in ("ensemble", "hiro"):
        modules[name].np = NumpyWithDraws(draws_theirs)
    start = differences(model, theirs)
    if max(r for _, _, r in start) > 0:
        raise RuntimeError("the copied weights differ before any update")
    total_it, losses = [0], []
    for n in range(args.updates):
        losses.append(one_update(model, theirs, modules, params, batches, draws_ours, draws_theirs, rng, total_it))
        if n == 0:
            first = differences(model, theirs)
    last = differences(model, theirs)
    probe = rng.choice(len(pools["states"]), size=200, replace=False)
    chosen = picks(model, theirs, modules, pools["states"][probe], batches.goals(200))
    lines = [f"Differential check: {args.updates} updates, batch {args.batch_size}, tau {args.tau}, seed {args.seed}, "
             f"ensemble_update {args.ensemble_update}, "
             f"{th.get_default_dtype()}, "
             f"{args.env_steps} env steps of data ({ENV_ID}, torch {th.__version__}).", ""]
    lines += table(first, last)
    worst_first, worst = (max(rows, key=lambda row: row[2]) for rows in (first, last))
    lines += ["", f"Largest relative difference after 1 update: {worst_first[2]:.2e} ({worst_first[0]}); "
              f"after {args.updates} updates: {worst[2]:.2e} ({worst[0]}).", "",
              "| loss | update 1 | update N |", "|---|---|---|"]
    for key in losses[0]:
        lines.append(f"| {key} | {losses[0][key]:.6g} | {losses[-1][key]:.6g} |")
    lines += ["", "Picks on 200 env states with random goals, noise off, after the updates: "
              + ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in chosen.items())]
    return lines


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--authors-dir", required=True, help="folder with their five files at 8bc8424")
    parser.add_argument("--updates", type=int, default=100)
    parser.add_argument("--batch-size", type=int, default=100)
    parser.add_argument("--tau", type=float, default=0.005, help="0 freezes every target network in both codes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--env-steps", type=int, default=3000, help="random-action env steps the batches are drawn from")
    parser.add_argument("--ensemble-update", default="simultaneous", choices=["simultaneous", "sequential"],
                        help="our HRL2E's ensemble_update (the preset's: simultaneous)")
    parser.add_argument("--float64", action="store_true",
                        help="both codes in float64: what is left is method, not rounding amplified by Adam's first steps")
    parser.add_argument("--out", help="also write the report (markdown) here")
    args = parser.parse_args(argv)
    lines = run(args)
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
