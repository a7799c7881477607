"""Training throughput (env steps/s) of HRL2E (K=3), HIRO and SB3's TD3 on AntMaze, side by side.

Run: ``python benchmarks/throughput.py [--steps 2000] [--warmup 200] [--threads 1 2] [--authors]``
or ``python benchmarks/throughput.py --machine``.

Every algorithm trains on the same task (``hrl2e/AntMaze-v0`` through ``GoalConditionedAntWrapper``;
TD3 sees the same flat observation as HRL2E's high level) with 300-300 networks, batch 100 and one
update per environment step. Learning (HRL2E's Gates included) starts after ``--learning-starts``
random steps; the default 1000 = batch x c puts one batch in the high-level buffer, so the high
level trains from the start. The clock starts ``--warmup`` steps later and runs for ``--steps``
steps, each an env step plus a full ``train()`` call, in ``--rounds`` slices where the algorithms
take turns. All algorithms are measured in the same process, for each torch thread count, so the
ratios compare like with like.

The script also counts the floating-point operations one training step performs (``flops_per_step``,
analytic, from the layer sizes), measures the machine's batched-matmul FLOP/s on the shapes the
ensemble uses, and prints the fraction of it each algorithm reaches.

``TD3-ftz`` is SB3's TD3 with its ``train()`` run with subnormals flushed to zero, as ours are
(``sb3_hrl2e.common.numerics.subnormals_flushed``), so the ratios can be read both ways; the goals
compare with plain TD3, what a user of SB3 gets.

``--authors`` also measures HRL2E and HIRO with the HRL2E authors' preset (the zoo's
``hrl2e/AntMazeHRL2E-v0`` entries: ``policy_delay=1``, Gates on ``(f(s), g)`` trained every 3c
updates, ...), on the same task and with the same batch, buffer and warm-up as the others.

``--machine`` only measures the machine's matmul rate on those shapes at each ``--threads`` count
(a few seconds), to tell before a long run which machine a stretch has: the HRL2E Fig. 3 runs of
rounds B-G (about 42 env steps/s at two threads) ran where one thread did 84 GFLOP/s of bmm, round H
(19-21 steps/s) where it did 31-33 (``docs/benchmarks.md``).

Goals (issue 11), at 1 torch thread unless said: HRL2E >= 0.35x TD3's steps/s and >= 70% of the
measured bmm rate; HIRO >= 0.8x; at 2 threads, HRL2E >= 0.5x.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch as th
import yaml
from stable_baselines3 import TD3

from sb3_hrl2e import HIRO, HRL2E
from sb3_hrl2e.common.numerics import subnormals_flushed
from sb3_hrl2e.common.wrappers import make_goal_conditioned_env

ENV = "AntMaze"
NET_ARCH = [300, 300]
BATCH = 100
TD3_FTZ = "TD3-ftz"  # SB3's TD3 with subnormals flushed in its train(), as HRL2E and HIRO do (no goal)
SHARED = "HRL2E-shared"  # optional variant: shared_minibatch=True, ensemble_target="own_action"
AUTHORS = "-authors"  # optional variants: the HRL2E authors' preset
# (algorithm, threads) -> minimum ratio of its steps/s to TD3's; (algorithm, threads) -> minimum share of the bmm rate
GOALS = {("HRL2E", 1): 0.35, ("HRL2E", 2): 0.5, ("HIRO", 1): 0.8}
BMM_GOALS = {("HRL2E", 1): 0.7}
# what the benchmark sets itself (or the task decides), not taken from a preset
NOT_FROM_PRESET = {"n_timesteps", "policy", "policy_kwargs", "buffer_size", "learning_starts", "batch_size",
                   "gate_learning_starts", "env_wrapper", "env_kwargs", "monitor_kwargs"}


def authors_preset(algo: str) -> dict:
    """The HRL2E authors' settings: the zoo's ``hrl2e/AntMazeHRL2E-v0`` entry of ``zoo_configs/<algo>.yml``,
    less what the benchmark sets itself."""
    path = Path(__file__).resolve().parent.parent / "zoo_configs" / f"{algo}.yml"
    entry = yaml.safe_load(path.read_text())["hrl2e/AntMazeHRL2E-v0"]
    return {key: value for key, value in entry.items() if key not in NOT_FROM_PRESET}


# ----- FLOPs per step, counted from the layer sizes -----


def mlp_flops(in_dim: int, out_dim: int, hidden: Sequence[int]) -> int:
    """Forward FLOPs of one sample through an MLP: ``2 * in * out`` per linear layer (multiply + add);
    biases, activations and ``tanh`` are ignored (they are O(width), not O(width^2))."""
    sizes = [in_dim, *hidden, out_dim]
    return sum(2 * a * b for a, b in zip(sizes[:-1], sizes[1:]))


@dataclass
class Dims:
    """Sizes that set the cost of an update: low-level state S, goal G, action A, high-level
    observation O, hidden layers, batch B, gate batch B', ensemble size K, interval c, TD3's
    policy delay d, correction candidates."""

    S: int
    G: int
    A: int
    O: int
    hidden: Sequence[int]
    B: int = 100
    gate_B: int = 100
    K: int = 3
    c: int = 10
    d: int = 2
    n_candidates: int = 10
    gate_in: int = 0  # 0: S + G, the paper's (s, g)
    gate_every: int = 1


def flops_per_step_hrl2e(x: Dims, gates: bool = True, shared_target: bool = False) -> dict[str, float]:
    """Matmul FLOPs of one HRL2E training step (one env step + one ``train()`` call), by part.

    A backward pass costs about twice its forward (gradients w.r.t. inputs and weights), so a
    forward + backward is ``3x`` forward. Adam, Polyak and sampling are elementwise (O(params)) and
    left out. With ``ensemble_target="member_action"`` and independent mini-batches (the defaults):

    - low-level target (Eq. 12): each member's target actor on its own batch, ``K * B`` actor
      samples; the 2K target critics on every member's batch, ``2K * K * B`` critic samples
      (the K x K target evaluations); with ``shared_target`` (``shared_minibatch=True`` and
      ``ensemble_target="own_action"``: one batch, each critic at its own actor's action) 2K target
      critics on B samples each;
    - low-level critics: 2K critics forward + backward on B samples each;
    - low-level actors, every ``d`` steps: K actors forward + backward on B, plus each member's Q1
      forward + backward on B (the gradient flows through the critic to the action);
    - Gates (Eq. 15), every ``gate_every`` steps: K gates forward + backward on ``B'`` samples each;
    - high level, every ``c`` steps: the off-policy correction's forward of actor u over
      ``B * n_candidates * c`` inputs (Eq. 11), the high target actor on B and 2 target critics on
      B, 2 critics forward + backward on B, and every ``d`` high-level updates the actor and Q1
      forward + backward on B;
    - acting: every member's actor on one observation each step (``step_hierarchy`` evaluates all
      K and picks one); every c steps the high actor and the K gates on one observation.
    """
    H, K, B = x.hidden, x.K, x.B
    actor = mlp_flops(x.S + x.G, x.A, H)
    critic = mlp_flops(x.S + x.G + x.A, 1, H)
    gate = mlp_flops(x.gate_in or x.S + x.G, 1, H)
    high_actor = mlp_flops(x.O, x.G, H)
    high_critic = mlp_flops(x.O + x.G, 1, H)
    parts = {
        "low target (Eq. 12)": K * B * actor + 2 * K * (1 if shared_target else K) * B * critic,
        "low critics": 3 * 2 * K * B * critic,
        "low actors (/d)": 3 * K * B * (actor + critic) / x.d,
        "gates": 3 * K * x.gate_B * gate / x.gate_every if gates else 0.0,
        "high correction (/c)": x.B * x.n_candidates * x.c * actor / x.c,
        "high TD3 (/c)": (B * high_actor + 2 * B * high_critic + 3 * 2 * B * high_critic
                          + 3 * B * (high_actor + high_critic) / x.d) / x.c,
        "acting": K * actor + (high_actor + (K * gate if gates else 0)) / x.c,
    }
    return parts


def flops_per_step_td3(obs_dim: int, act_dim: int, hidden: Sequence[int], B: int = 100, d: int = 2) -> dict[str, float]:
    """Matmul FLOPs of one SB3 TD3 step, counted like ``flops_per_step_hrl2e``: target actor on B
    and 2 target critics on B; 2 critics forward + backward on B; every ``d`` steps the actor and
    Q1 forward + backward on B; acting: the actor on one observation."""
    actor = mlp_flops(obs_dim, act_dim, hidden)
    critic = mlp_flops(obs_dim + act_dim, 1, hidden)
    return {
        "target": B * actor + 2 * B * critic,
        "critics": 3 * 2 * B * critic,
        "actor (/d)": 3 * B * (actor + critic) / d,
        "acting": actor,
    }


def best_time(function, repeats: int, loops: int = 3, warmup: int = 1) -> float:
    """Seconds per call of ``function``: the best of ``loops`` loops of ``repeats`` calls, after
    ``warmup`` calls."""
    for _ in range(warmup):
        function()
    best = float("inf")
    for _ in range(loops):
        start = time.perf_counter()
        for _ in range(repeats):
            function()
        best = min(best, (time.perf_counter() - start) / repeats)
    return best


def matmul_flops_per_second(k: int = 3, batch: int = BATCH, width: int = 300, repeats: int = 300) -> tuple[float, float]:
    """Measured FLOP/s of ``th.bmm`` (k, batch, width) x (k, width, width) (the ensemble's hidden
    layer) and of the single ``(batch, width) x (width, width)`` matmul (a TD3 hidden layer), at the
    current thread count; best of 5 timings of ``repeats`` products each."""
    results = []
    for shape_a, shape_b in (((k, batch, width), (k, width, width)), ((batch, width), (width, width))):
        a, b = th.randn(*shape_a), th.randn(*shape_b)
        op = th.bmm if a.dim() == 3 else th.mm
        flops = 2 * np.prod(shape_a) * width
        results.append(flops / best_time(lambda: op(a, b), repeats, loops=5, warmup=20))
    return results[0], results[1]


def task_dims() -> Dims:
    """The benchmark task's sizes and HRL2E's default settings (K = 3), read off a probe model."""
    probe = HRL2E(make_goal_conditioned_env(ENV), learning_starts=1, policy_kwargs=dict(net_arch=NET_ARCH), buffer_size=1000)
    return Dims(S=probe.state_dim, G=len(probe.goal_indices), A=probe.action_space.shape[0],
                O=probe.observation_space.shape[0], hidden=NET_ARCH, B=BATCH, gate_B=probe.gate_batch_size,
                K=3, c=probe.c, d=probe.policy_delay, n_candidates=probe.n_correction_candidates)


def flops_per_step(name: str, dims: Dims) -> dict[str, float]:
    """Matmul FLOPs of one training step of variant ``name``, by part."""
    if name.startswith("TD3"):
        return flops_per_step_td3(dims.O, dims.A, NET_ARCH, BATCH, 2)
    return flops_per_step_hrl2e(variant_dims(name, dims), gates=not name.startswith("HIRO"), shared_target=name == SHARED)


# ----- throughput -----


def settings(name: str) -> dict:
    """The constructor arguments that make variant ``name`` differ from its algorithm's defaults."""
    if name == SHARED:
        return dict(shared_minibatch=True, ensemble_target="own_action")
    if name.endswith(AUTHORS):
        return authors_preset(name[: -len(AUTHORS)].lower())
    return {}


def build(name: str, learning_starts: int, seed: int = 0, net_arch: Sequence[int] = tuple(NET_ARCH)):
    """Variant ``name`` on the benchmark's task, with ``net_arch`` networks (default 300-300)."""
    env = make_goal_conditioned_env(ENV)
    common = dict(policy_kwargs=dict(net_arch=list(net_arch)), batch_size=BATCH, learning_starts=learning_starts,
                  buffer_size=200_000, seed=seed, verbose=0)
    if name.startswith("TD3"):
        model = TD3("MlpPolicy", env, train_freq=1, gradient_steps=1, device="cpu", **common)
        if name == TD3_FTZ:
            train = model.train
            model.train = lambda *args, **kwargs: flushed(train, *args, **kwargs)
        return model
    if name.startswith("HIRO"):
        return HIRO(env, device="cpu", **settings(name), **common)
    return HRL2E(env, gate_learning_starts=0, device="cpu", **settings(name), **common)


def flushed(function, *args, **kwargs):
    """``function(*args, **kwargs)`` with subnormals flushed to zero (``subnormals_flushed``)."""
    with subnormals_flushed():
        return function(*args, **kwargs)


def variant_dims(name: str, dims: Dims) -> Dims:
    """``dims`` with the ensemble size, policy delay and Gates of variant ``name``."""
    kwargs = settings(name)
    gate_in = 2 * dims.G if kwargs.get("gate_input") == "position" else 0
    return replace(dims, K=1 if name.startswith("HIRO") else dims.K, d=kwargs.get("policy_delay", dims.d),
                   gate_in=gate_in, gate_every=kwargs.get("gate_train_freq", 1))


def steps_per_second(names: Sequence[str], steps: int, warmup: int, learning_starts: int, rounds: int) -> dict[str, float]:
    """Env steps/s of training each of ``names`` over ``steps`` steps after ``learning_starts + warmup``.

    The clock runs in ``rounds`` slices of ``steps / rounds`` steps, the algorithms taking turns, so
    a machine whose speed drifts during the run (a shared VM's does) slows every algorithm alike.
    """
    return interleaved_rates({name: build(name, learning_starts) for name in names}, steps, learning_starts + warmup, rounds)


def interleaved_rates(models: dict, steps: int, untimed: int, rounds: int) -> dict[str, float]:
    """Env steps/s of training each of ``models`` (name -> model) over ``steps`` steps after ``untimed``
    ones, the clock running in ``rounds`` slices with the models taking turns."""
    for model in models.values():
        model.learn(untimed)
    elapsed = dict.fromkeys(models, 0.0)
    for _ in range(rounds):
        for name, model in models.items():
            start = time.perf_counter()
            model.learn(steps // rounds, reset_num_timesteps=False)
            elapsed[name] += time.perf_counter() - start
    return {name: rounds * (steps // rounds) / seconds for name, seconds in elapsed.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=2000, help="measured training steps per algorithm")
    parser.add_argument("--warmup", type=int, default=200, help="training steps before the clock starts")
    parser.add_argument("--learning-starts", type=int, default=1000,
                        help="random steps before learning (>= batch * c, so the high level trains from the start)")
    parser.add_argument("--rounds", type=int, default=4, help="slices the measured steps are taken in, the algorithms taking turns")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="torch thread counts")
    parser.add_argument("--shared", action="store_true",
                        help=f"also measure {SHARED}: HRL2E with shared_minibatch=True, ensemble_target='own_action' (no goal)")
    parser.add_argument("--authors", action="store_true",
                        help="also measure HIRO and HRL2E with the HRL2E authors' preset (policy_delay=1, ...; no goal)")
    parser.add_argument("--machine", action="store_true", help="only the machine's matmul rate at each thread count")
    args = parser.parse_args()
    if args.machine:
        for threads in args.threads:
            th.set_num_threads(threads)
            bmm, mm = matmul_flops_per_second()
            print(f"{threads} thread{'s' if threads > 1 else ''}: bmm (3,{BATCH},300)x(3,300,300) {bmm / 1e9:.1f} GFLOP/s, "
                  f"mm ({BATCH},300)x(300,300) {mm / 1e9:.1f} GFLOP/s")
        return
    names = ["TD3", TD3_FTZ, "HIRO", "HRL2E"] + ([SHARED] if args.shared else []) + ([f"HIRO{AUTHORS}", f"HRL2E{AUTHORS}"] if args.authors else [])

    dims = task_dims()
    flops = {name: flops_per_step(name, dims) for name in names}
    totals = {name: sum(parts.values()) for name, parts in flops.items()}
    print(f"torch {th.__version__}, {th.get_num_threads()} default threads; task {ENV} "
          f"(S={dims.S}, G={dims.G}, A={dims.A}, O={dims.O}), nets {NET_ARCH}, batch {BATCH}")
    print(f"measured {args.steps} steps in {args.rounds} interleaved rounds, after {args.learning_starts} random + {args.warmup} warm-up steps\n")
    print("Matmul FLOPs per env step (analytic, see flops_per_step_hrl2e):")
    for name in names:
        parts = flops[name]
        detail = ", ".join(f"{part} {value / 1e6:.1f}" for part, value in parts.items())
        print(f"  {name:<14} {totals[name] / 1e6:8.1f} MFLOP  ({detail})")
    print()

    print(f"{'threads':>7} {'algo':<14} {'steps/s':>8} {'ms/step':>8} {'vs TD3':>7} {'goal':>7} {'':>4} "
          f"{'GFLOP/s':>8} {'of bmm':>7} goal", flush=True)
    for threads in args.threads:
        th.set_num_threads(threads)
        bmm_before, mm_before = matmul_flops_per_second()
        rates = steps_per_second(names, args.steps, args.warmup, args.learning_starts, args.rounds)
        bmm_after, mm_after = matmul_flops_per_second()
        bmm, mm = (bmm_before + bmm_after) / 2, (mm_before + mm_after) / 2
        for name in names:
            rate = rates[name]
            ratio = rate / rates["TD3"]
            goal = GOALS.get((name, threads))
            verdict = "" if goal is None else ("pass" if ratio >= goal else "FAIL")
            goal_text = "" if goal is None else f">={goal:.2f}x"
            achieved = totals[name] * rate
            share_goal = BMM_GOALS.get((name, threads))
            share_text = "" if share_goal is None else (
                f">={share_goal:.0%} " + ("pass" if achieved / bmm >= share_goal else "FAIL"))
            print(f"{threads:>7} {name:<14} {rate:>8.1f} {1e3 / rate:>8.1f} {ratio:>6.2f}x {goal_text:>7} {verdict:>4} "
                  f"{achieved / 1e9:>8.1f} {achieved / bmm:>6.0%} {share_text}", flush=True)
        print(f"{'':>7} machine: bmm (3,100,300)x(3,300,300) {bmm / 1e9:.1f} GFLOP/s ({bmm_before / 1e9:.1f} before, "
              f"{bmm_after / 1e9:.1f} after), mm (100,300)x(300,300) {mm / 1e9:.1f} GFLOP/s; "
              f"1-min load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs", flush=True)

if __name__ == "__main__":
    main()
