"""How fast a training step could be on these kernels, against how fast it is, for SB3's TD3,
HIRO and HRL2E on AntMaze, side by side at each torch thread count.

Run: ``python benchmarks/step_breakdown.py [--steps 400] [--threads 1 2] [--authors]``.

Timing the ops inside a step distorts them: ``torch.profiler`` counts its own bookkeeping in each
op's time (the script prints, for one small ``bmm`` of the step, its time and what the profiler
reports for it), and a Python ``TorchDispatchMode``
timer evicts the ops' data between them. So every figure here is an uninstrumented timing, in ms per env step,
over ``--steps`` steps per algorithm:

- ``wall``: ``learn()`` (an env step and a ``train()`` call per step) as ``throughput.py`` times
  it, in ``--rounds`` slices with the algorithms taking turns; ``rollout``: the same with
  ``train()`` skipped (env step, acting, SB3's loop, buffers); ``8-8``: ``wall`` of the same
  algorithm with 8-8 networks, whose arithmetic is nearly free: the per-step cost of Python,
  dispatch, autograd, the env, SB3's loop and the buffers;
- ``matmul``: the step's matmul calls (recorded with their operand layouts by
  ``MatmulRecorder``, a ``TorchDispatchMode``, over ``--steps`` more steps) on their own: each
  distinct call timed in a loop on operands that stay in cache, times its count;
- ``optim``: each optimizer's ``step()`` on its own (on a deep copy, so the model is untouched),
  times the number of steps it took per env step;
- ``env``: the raw ``env.step`` of the task with random actions.

``floor`` = ``matmul`` + ``optim`` + ``env``: no step is faster than its matmuls, its optimizer's
pass over the weights and the physics. ``eager`` = ``matmul`` + ``optim`` + ``8-8``: today's code
if its matmuls ran in the step as fast as alone and its elementwise ops (ReLU, bias gradients,
Polyak, losses) cost nothing beyond their dispatch. ``rest`` = ``wall`` - ``eager``: what those
two take now. Each is shown with the FLOP rate it means (share of the bmm rate) and its ratio to
TD3's ``wall``; for each of issue 11's goals the script prints the step time it needs.
"""

from __future__ import annotations

import argparse
import copy
import time
from collections import Counter

import torch as th
from torch.optim.optimizer import register_optimizer_step_post_hook
from torch.profiler import ProfilerActivity, profile
from torch.utils._python_dispatch import TorchDispatchMode

import throughput as tp
from sb3_hrl2e.common.wrappers import make_goal_conditioned_env

MATMULS = {"bmm", "baddbmm", "mm", "addmm"}
TINY = (8, 8)  # networks whose arithmetic is nearly free: what is left is the per-step overhead


class MatmulRecorder(TorchDispatchMode):
    """Counts the matmul calls that reach the dispatcher (from Python or the autograd engine) by
    op, operand layouts and keyword arguments, and the ``step()`` calls of each optimizer."""

    def __init__(self):
        super().__init__()
        self.calls: Counter = Counter()
        self.optimizer_steps: Counter = Counter()  # optimizer -> step() calls

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        kwargs = kwargs or {}
        if func.__name__.split(".")[0] in MATMULS:
            self.calls[(func, tuple(layout(a) for a in args), tuple(sorted(kwargs.items())))] += 1
        return func(*args, **kwargs)

    def __enter__(self):
        self._hook = register_optimizer_step_post_hook(lambda optimizer, *_: self.optimizer_steps.update([optimizer]))
        return super().__enter__()

    def __exit__(self, *exc):
        self._hook.remove()
        return super().__exit__(*exc)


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


def matmuls_alone(calls: Counter) -> float:
    """Seconds the recorded matmul calls take on their own, each distinct call on operands that
    stay in cache, times its count."""
    total = 0.0
    for (func, specs, kwargs), count in calls.items():
        args, kwargs = [operand(spec) for spec in specs], dict(kwargs)
        total += tp.best_time(lambda: func(*args, **kwargs), repeats=20) * count
    return total


def optimizers_alone(steps: Counter) -> float:
    """Seconds the counted optimizer steps take on their own: each optimizer's ``step()`` on a deep
    copy (parameters, gradients and state copied; missing gradients random), times its count."""
    total = 0.0
    for optimizer, count in steps.items():
        clone = copy.deepcopy(optimizer)
        for group in clone.param_groups:
            for param in group["params"]:
                if param.grad is None:
                    param.grad = th.randn_like(param)
        total += tp.best_time(clone.step, repeats=20) * count
    return total


def profiler_cost(repeats: int = 200) -> tuple[float, float, float]:
    """us per call of the step's (6, 100, 1) x (6, 1, 300) ``bmm`` (the low-level critics' output
    layer backward): timed plainly, and as ``torch.profiler`` reports it, without and with
    ``record_shapes``."""
    a, b = th.randn(6, 100, 1), th.randn(6, 1, 300)
    timings = [tp.best_time(lambda: th.bmm(a, b), repeats)]
    for record_shapes in (False, True):
        with profile(activities=[ProfilerActivity.CPU], record_shapes=record_shapes) as prof:
            for _ in range(repeats):
                th.bmm(a, b)
        event = next(e for e in prof.key_averages() if e.key == "aten::bmm")
        timings.append(event.cpu_time_total * 1e-6 / event.count)
    return tuple(t * 1e6 for t in timings)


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


def kernels_alone(model, steps: int) -> tuple[float, float]:
    """ms per env step of the matmuls and of the optimizer steps of ``steps`` training steps, each
    on its own."""
    with MatmulRecorder() as recorder:
        model.learn(steps, reset_num_timesteps=False)
    return matmuls_alone(recorder.calls) / steps * 1e3, optimizers_alone(recorder.optimizer_steps) / steps * 1e3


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=400, help="training steps per measurement")
    parser.add_argument("--warmup", type=int, default=200, help="training steps before measuring")
    parser.add_argument("--learning-starts", type=int, default=1000, help="random steps before learning")
    parser.add_argument("--rounds", type=int, default=4, help="slices the wall, rollout and 8-8 times are taken in, the algorithms taking turns")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="torch thread counts")
    parser.add_argument("--authors", action="store_true", help="also HIRO and HRL2E with the HRL2E authors' preset")
    args = parser.parse_args()
    names = ["TD3", "HIRO", "HRL2E"] + ([f"HIRO{tp.AUTHORS}", f"HRL2E{tp.AUTHORS}"] if args.authors else [])

    dims = tp.task_dims()
    flops = {name: sum(tp.flops_per_step(name, dims).values()) for name in names}

    models = {name: tp.build(name, args.learning_starts) for name in names}
    tiny = {name: tp.build(name, args.learning_starts, net_arch=TINY) for name in names}
    for model in [*models.values(), *tiny.values()]:
        model.learn(args.learning_starts + args.warmup)
    print(f"torch {th.__version__}; task {tp.ENV}, nets {tp.NET_ARCH}, batch {tp.BATCH}; {args.steps} steps per "
          f"measurement after {args.learning_starts} random + {args.warmup} warm-up steps; ms per env step\n")
    print(f"{'threads':>7} {'algo':<14} {'wall':>6} {'rollout':>7} {'8-8':>5} {'matmul':>6} {'optim':>5} {'env':>5} | "
          f"{'floor':>6} {'of bmm':>6} {'vs TD3':>6} | {'eager':>6} {'of bmm':>6} {'vs TD3':>6} | {'rest':>5}")
    print(f"{'':>52}(matmul + optim + env)  (matmul + optim + 8-8)  (wall - eager)", flush=True)
    for threads in args.threads:
        th.set_num_threads(threads)
        bmm_before, _ = tp.matmul_flops_per_second()
        plain, profiled, with_shapes = profiler_cost()
        env = env_step_ms(args.steps)
        wall, rollout, overhead = (dict.fromkeys(names, 0.0) for _ in range(3))
        for _ in range(args.rounds):  # the algorithms take turns, so a drifting machine slows them alike
            for name in names:
                wall[name] += ms_per_step(models[name], args.steps // args.rounds) / args.rounds
                rollout[name] += ms_per_step(models[name], args.steps // args.rounds, train=False) / args.rounds
                overhead[name] += ms_per_step(tiny[name], args.steps // args.rounds) / args.rounds
        alone = {name: kernels_alone(model, args.steps) for name, model in models.items()}
        bmm_after, _ = tp.matmul_flops_per_second()
        bmm = (bmm_before + bmm_after) / 2
        floors, eager = {}, {}
        for name in names:
            matmul, optim = alone[name]
            floors[name], eager[name] = matmul + optim + env, matmul + optim + overhead[name]
            cells = []
            for ms in (floors[name], eager[name]):
                cells.append(f"{ms:>6.2f} {flops[name] / ms * 1e3 / bmm:>6.0%} {wall['TD3'] / ms:>5.2f}x")
            print(f"{threads:>7} {name:<14} {wall[name]:>6.2f} {rollout[name]:>7.2f} {overhead[name]:>5.2f} "
                  f"{matmul:>6.2f} {optim:>5.2f} {env:>5.2f} | {cells[0]} | {cells[1]} | {wall[name] - eager[name]:>5.2f}",
                  flush=True)
        print(f"{'':>7} machine: bmm (3,100,300)x(3,300,300) {bmm / 1e9:.1f} GFLOP/s "
              f"({bmm_before / 1e9:.1f} before, {bmm_after / 1e9:.1f} after); a (6,100,1)x(6,1,300) bmm takes "
              f"{plain:.0f} us; torch.profiler reports {profiled:.0f} us, {with_shapes:.0f} with record_shapes")
        for (name, goal_threads), goal in sorted(tp.GOALS.items()):
            if goal_threads == threads and name in names:
                report_goal(f"{name} >= {goal:.2f}x TD3", wall["TD3"] / goal, floors[name], eager[name], wall[name])
        for (name, goal_threads), share in sorted(tp.BMM_GOALS.items()):
            if goal_threads == threads and name in names:
                report_goal(f"{name} >= {share:.0%} of bmm", flops[name] / (share * bmm) * 1e3, floors[name], eager[name],
                            wall[name])
        print(flush=True)


def report_goal(goal: str, needed_ms: float, floor_ms: float, eager_ms: float, wall_ms: float) -> None:
    """The step time a goal needs, against the floor, the eager estimate and the step now."""
    print(f"{'':>7} goal {goal}: needs <= {needed_ms:.2f} ms/step; floor {floor_ms:.2f}, eager {eager_ms:.2f}, "
          f"now {wall_ms:.2f}")


if __name__ == "__main__":
    main()
