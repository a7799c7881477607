"""Where the time of a training step goes, and the fastest step the same kernels allow, for SB3's
TD3, HIRO and HRL2E on AntMaze, side by side at each torch thread count.

Run: ``python benchmarks/step_breakdown.py [--steps 400] [--threads 1 2] [--authors]``.

The algorithms are built, warmed up and counted (FLOPs per step) as in ``throughput.py``. Then,
at each thread count and for each algorithm, in ms per env step, over ``--steps`` steps each:

- ``wall``: ``learn()`` (an env step and a ``train()`` call per step), timed as ``throughput.py``
  times it, in ``--rounds`` slices with the algorithms taking turns; ``rollout``: the same with
  ``train()`` skipped (env step, acting, SB3's loop, buffers);
- under ``torch.profiler``, the kernel-level ATen ops (an ``aten::`` op not called by another
  one, with what it calls) in three classes: ``matmul`` (``bmm``, ``baddbmm``, ``mm``,
  ``addmm``, and ops that call them, such as ``linear``; with the copy of a fused bias), ``optim``
  (the ops inside ``Optimizer.step``) and ``other`` (ReLUs and their backward, bias gradients,
  losses, Polyak averaging, noise, sampling moves, ...). The profiler's own cost per op is small
  against these, but it makes the profiled step a little slower than ``wall``;
- ``alone``: the matmul calls of as many more steps (recorded by ``MatmulRecorder``, a
  ``TorchDispatchMode``) on their own, each distinct call (op and operand layouts) timed in a loop
  on operands that stay in cache, times its count (the better of two passes);
- ``env``: the raw ``env.step`` of the task with random actions;
- ``8-8``: ``wall`` of the same algorithm with 8-8 networks (taking its turn in the same rounds):
  what a step costs when its arithmetic is nearly free, i.e. Python, dispatch, autograd, the env,
  SB3's loop and the buffers.

``floor`` = ``alone`` + ``optim`` + ``env``: a step needs at least its matmuls, its optimizer's
memory-bound pass and the physics. The FLOP rate (of the analytic count) and the ratio to TD3's
``wall`` at that floor are the best an implementation on these kernels could reach. ``eager`` =
``alone`` + ``optim`` + ``8-8``: the same with the fixed per-step cost of today's eager code, the
best it could do if its matmuls ran in the step as fast as alone and its elementwise ops were free.
For each of issue 11's goals the script prints the step time the goal needs against both; below
each table, the most expensive ``other`` ops.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

import torch as th
from torch.profiler import ProfilerActivity, profile
from torch.utils._python_dispatch import TorchDispatchMode

import throughput as tp
from sb3_hrl2e.common.wrappers import make_goal_conditioned_env

MATMULS = {"bmm", "baddbmm", "mm", "addmm"}
ATEN_MATMULS = {f"aten::{name}" for name in MATMULS}
CLASSES = ("matmul", "optimizer", "other")
TINY = (8, 8)  # networks whose arithmetic is nearly free: what is left is the per-step overhead


class MatmulRecorder(TorchDispatchMode):
    """Counts the matmul calls that reach the dispatcher (from Python or the autograd engine) by
    op, operand layouts and keyword arguments, so that they can be replayed on their own."""

    def __init__(self):
        super().__init__()
        self.calls: Counter = Counter()

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        kwargs = kwargs or {}
        if func.__name__.split(".")[0] in MATMULS:
            self.calls[(func, tuple(layout(a) for a in args), tuple(sorted(kwargs.items())))] += 1
        return func(*args, **kwargs)


def is_matmul(event) -> bool:
    """A profiler event that is a matmul or calls one (``aten::linear`` calls ``aten::addmm``)."""
    return event.name in ATEN_MATMULS or any(is_matmul(child) for child in event.cpu_children)


def op_times(events) -> tuple[dict[str, float], Counter]:
    """Seconds in the kernel-level ATen ops of a profile (an ``aten::`` op not called by another
    one, with what it calls), by class, and the ``other`` ones by name."""
    times, other = dict.fromkeys(CLASSES, 0.0), Counter()
    for event in events:
        if not event.name.startswith("aten::"):
            continue
        nested, in_optimizer, parent = False, False, event.cpu_parent
        while parent is not None:
            nested = nested or parent.name.startswith("aten::")
            in_optimizer = in_optimizer or parent.name.startswith("Optimizer.step")
            parent = parent.cpu_parent
        if nested:
            continue
        seconds = event.cpu_time_total * 1e-6
        kind = "optimizer" if in_optimizer else "matmul" if is_matmul(event) else "other"
        times[kind] += seconds
        if kind == "other":
            other[event.name.removeprefix("aten::")] += seconds
    return times, other


def layout(arg):
    """A tensor argument as its (shape, strides); anything else as it is."""
    return (tuple(arg.shape), tuple(arg.stride())) if isinstance(arg, th.Tensor) else arg


def operand(spec):
    """A random tensor with a recorded layout (a broadcast bias keeps its zero strides)."""
    if not (isinstance(spec, tuple) and len(spec) == 2 and isinstance(spec[0], tuple)):
        return spec
    shape, strides = spec
    size = 1 + sum((n - 1) * stride for n, stride in zip(shape, strides))
    return th.randn(size).as_strided(shape, strides)


def matmuls_alone(calls: Counter, repeats: int = 20) -> float:
    """Seconds the recorded matmul calls take on their own: each distinct call timed in a loop on
    operands that stay in cache (best of 3 loops), times its count."""
    total = 0.0
    for (func, specs, kwargs), count in calls.items():
        args, kwargs = [operand(spec) for spec in specs], dict(kwargs)
        func(*args, **kwargs)
        best = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            for _ in range(repeats):
                func(*args, **kwargs)
            best = min(best, (time.perf_counter() - start) / repeats)
        total += best * count
    return total


def ms_per_step(model, steps: int, train: bool = True) -> float:
    """ms per env step of ``model.learn(steps)``; with ``train=False``, ``train()`` is skipped."""
    if not train:
        model.train = lambda *args, **kwargs: None
    try:
        start = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False)
        return (time.perf_counter() - start) / steps * 1e3
    finally:
        if not train:
            del model.train


def timed_ops(model, steps: int) -> tuple[dict[str, float], Counter, Counter]:
    """Over ``steps`` training steps under ``torch.profiler``: ms per env step of each class of
    ops, and the ``other`` ops by name; over as many more, the matmul calls, with the ms per step
    they take alone."""
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        model.learn(steps, reset_num_timesteps=False)
    times, other = op_times(prof.events())
    with MatmulRecorder() as recorder:
        model.learn(steps, reset_num_timesteps=False)
    result = {kind: value / steps * 1e3 for kind, value in times.items()}
    result["alone"] = matmuls_alone(recorder.calls) / steps * 1e3
    return result, Counter({name: value / steps * 1e3 for name, value in other.items()}), recorder.calls


def env_step_ms(steps: int, seed: int = 0) -> float:
    """ms per raw ``env.step`` of the benchmark's task, random actions, resets included."""
    env = make_goal_conditioned_env(tp.ENV)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return (time.perf_counter() - start) / steps * 1e3


def report_goal(goal: str, needed_ms: float, floor_ms: float, eager_ms: float, wall_ms: float) -> None:
    """The step time a goal needs, against the floor, the eager estimate and the step now."""
    print(f"{'':>7} goal {goal}: needs <= {needed_ms:.2f} ms/step; floor {floor_ms:.2f}, eager {eager_ms:.2f}, "
          f"now {wall_ms:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400, help="training steps per measurement")
    parser.add_argument("--warmup", type=int, default=200, help="training steps before measuring")
    parser.add_argument("--learning-starts", type=int, default=1000, help="random steps before learning")
    parser.add_argument("--rounds", type=int, default=4, help="slices the wall and rollout times are taken in, the algorithms taking turns")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="torch thread counts")
    parser.add_argument("--authors", action="store_true", help="also HIRO and HRL2E with the HRL2E authors' preset")
    args = parser.parse_args()
    names = ["TD3", "HIRO", "HRL2E"] + ([f"HIRO{tp.AUTHORS}", f"HRL2E{tp.AUTHORS}"] if args.authors else [])

    probe = tp.HRL2E(make_goal_conditioned_env(tp.ENV), learning_starts=1, policy_kwargs=dict(net_arch=tp.NET_ARCH), buffer_size=1000)
    dims = tp.Dims(S=probe.state_dim, G=len(probe.goal_indices), A=probe.action_space.shape[0],
                   O=probe.observation_space.shape[0], hidden=tp.NET_ARCH, B=tp.BATCH, gate_B=probe.gate_batch_size,
                   K=3, c=probe.c, d=probe.policy_delay, n_candidates=probe.n_correction_candidates)
    del probe
    flops = {"TD3": sum(tp.flops_per_step_td3(dims.O, dims.A, tp.NET_ARCH, tp.BATCH, 2).values())}
    for name in names[1:]:
        flops[name] = sum(tp.flops_per_step_hrl2e(tp.variant_dims(name, dims), gates=not name.startswith("HIRO")).values())

    models = {name: tp.build(name, args.learning_starts) for name in names}
    tiny = {name: tp.build(name, args.learning_starts, net_arch=TINY) for name in names}
    for model in [*models.values(), *tiny.values()]:
        model.learn(args.learning_starts + args.warmup)
    print(f"torch {th.__version__}; task {tp.ENV}, nets {tp.NET_ARCH}, batch {tp.BATCH}; {args.steps} steps per "
          f"measurement after {args.learning_starts} random + {args.warmup} warm-up steps; ms per env step\n")
    print(f"{'threads':>7} {'algo':<14} {'wall':>6} {'rollout':>7} {'8-8':>5} | {'matmul':>6} {'optim':>6} {'other':>6} | "
          f"{'alone':>6} {'env':>5} {'floor':>6} {'of bmm':>6} {'vs TD3':>6} | {'eager':>6} {'of bmm':>6} {'vs TD3':>6}")
    print(f"{'':>37}(profiled in the step)    (floor = alone + optim + env)    (eager = alone + optim + 8-8)", flush=True)
    for threads in args.threads:
        th.set_num_threads(threads)
        bmm_before, _ = tp.matmul_flops_per_second()
        env = env_step_ms(args.steps)
        wall, rollout, overhead = (dict.fromkeys(names, 0.0) for _ in range(3))
        slice_steps = args.steps // args.rounds
        for _ in range(args.rounds):  # the algorithms take turns, so a drifting machine slows them alike
            for name in names:
                wall[name] += ms_per_step(models[name], slice_steps) / args.rounds
                rollout[name] += ms_per_step(models[name], slice_steps, train=False) / args.rounds
                overhead[name] += ms_per_step(tiny[name], slice_steps) / args.rounds
        timed = {name: timed_ops(model, args.steps) for name, model in models.items()}
        for name, (times, _, calls) in timed.items():  # matmuls alone: the better of two passes, far apart in time
            times["alone"] = min(times["alone"], matmuls_alone(calls) / args.steps * 1e3)
        bmm_after, _ = tp.matmul_flops_per_second()
        bmm = (bmm_before + bmm_after) / 2
        floors, eager = {}, {}
        for name in names:
            p = timed[name][0]
            floors[name] = p["alone"] + p["optimizer"] + env
            eager[name] = p["alone"] + p["optimizer"] + overhead[name]
            at_floor, at_eager = flops[name] / floors[name] * 1e3, flops[name] / eager[name] * 1e3
            print(f"{threads:>7} {name:<14} {wall[name]:>6.2f} {rollout[name]:>7.2f} {overhead[name]:>5.2f} | "
                  f"{p['matmul']:>6.2f} {p['optimizer']:>6.2f} {p['other']:>6.2f} | {p['alone']:>6.2f} {env:>5.2f} "
                  f"{floors[name]:>6.2f} {at_floor / bmm:>6.0%} {wall['TD3'] / floors[name]:>5.2f}x | "
                  f"{eager[name]:>6.2f} {at_eager / bmm:>6.0%} {wall['TD3'] / eager[name]:>5.2f}x", flush=True)
        print(f"{'':>7} machine: bmm (3,100,300)x(3,300,300) {bmm / 1e9:.1f} GFLOP/s "
              f"({bmm_before / 1e9:.1f} before, {bmm_after / 1e9:.1f} after)")
        for name in names[1:]:
            top = ", ".join(f"{op} {ms:.2f}" for op, ms in timed[name][1].most_common(6))
            print(f"{'':>7} {name} other ops (ms/step): {top}")
        for (name, goal_threads), goal in sorted(tp.GOALS.items()):
            if goal_threads == threads and name in names:
                report_goal(f"{name} >= {goal:.2f}x TD3", wall["TD3"] / goal, floors[name], eager[name], wall[name])
        for (name, goal_threads), share in sorted(tp.BMM_GOALS.items()):
            if goal_threads == threads and name in names:
                report_goal(f"{name} >= {share:.0%} of bmm", flops[name] / (share * bmm) * 1e3, floors[name], eager[name],
                            wall[name])
        print(flush=True)


if __name__ == "__main__":
    main()
