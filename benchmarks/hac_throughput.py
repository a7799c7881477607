"""Training throughput (env steps/s, learning included) of HAC next to HRL2E on AntMaze, and of HAC's
AntMaze preset with fused and with per-tensor Adam.

Run: ``python benchmarks/hac_throughput.py [--steps 2000] [--learning-starts 1000] [--env AntMaze]``
and ``python benchmarks/hac_throughput.py --preset [--steps 2000] [--rounds 4]``.

Without ``--preset``: both algorithms with their default networks (300-300), batch 100 and update
schedule; each first collects ``--learning-starts`` random steps (not timed), then ``--steps``
training steps are timed.

With ``--preset``: HAC with the zoo's ``hrl2e/AntMazeHRL2E-v0`` entry of ``zoo_configs/hac.yml``
(H = 27, ten top-level updates every H steps, policy delay 1; the benchmark's own warm-up, batch 100
and buffer 2e5) on that task, twice: as it is (fused Adam, the default) and with PyTorch's per-tensor
Adam (``optimizer_kwargs={}``, HAC's optimizer before 2026-12-18). The timed steps are taken in
``--rounds`` slices with the variants taking turns, so a machine whose speed drifts slows all of
them alike.

One torch thread throughout. Figures depend on the machine and on what else runs on it: compare
them only within one run.
"""

from __future__ import annotations

import argparse
import time

import torch as th

from sb3_hrl2e import HAC, HRL2E
from sb3_hrl2e.common.wrappers import make_goal_conditioned_env
from throughput import authors_preset, interleaved_rates

PRESET_TASK = "hrl2e/AntMazeHRL2E-v0"


def training_rate(algo: type, env: str, steps: int, learning_starts: int, seed: int = 0) -> float:
    """Env steps per second of ``algo`` over ``steps`` steps after ``learning_starts`` random ones."""
    model = algo(env, learning_starts=learning_starts, seed=seed)
    model.learn(learning_starts + 1)
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def preset_variants(learning_starts: int, seed: int = 0) -> dict[str, HAC]:
    """HAC with the AntMazeHRL2E preset: as it is (fused Adam) and with per-tensor Adam."""
    preset = authors_preset("hac")
    settings = dict(learning_starts=learning_starts, batch_size=100, buffer_size=200_000, seed=seed)

    def build(optimizer_kwargs: dict | None) -> HAC:
        env = make_goal_conditioned_env(PRESET_TASK, terminate_on_success=False)
        return HAC(env, **preset, **settings, policy_kwargs=dict(net_arch=[300, 300], optimizer_kwargs=optimizer_kwargs))

    return {"fused Adam": build(None), "per-tensor Adam": build({})}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=2000, help="timed training steps per algorithm or variant")
    parser.add_argument("--learning-starts", type=int, default=1000, help="random warm-up steps (untimed)")
    parser.add_argument("--env", default="AntMaze", help="the task without --preset")
    parser.add_argument("--preset", action="store_true", help=f"HAC's {PRESET_TASK} preset, both optimizers")
    parser.add_argument("--rounds", type=int, default=4, help="with --preset: turns the variants take")
    args = parser.parse_args(argv)
    th.set_num_threads(1)
    if args.preset:
        rates = interleaved_rates(preset_variants(args.learning_starts), args.steps, args.learning_starts + 1, args.rounds)
        for name, rate in rates.items():
            print(f"HAC {PRESET_TASK} preset, {name:16s} {rate:7.1f} training steps/s ({args.steps} steps, 1 torch thread)")
        print(f"fused / per-tensor Adam: {rates['fused Adam'] / rates['per-tensor Adam']:.2f}")
        return
    rates = {algo.__name__: training_rate(algo, args.env, args.steps, args.learning_starts) for algo in (HRL2E, HAC)}
    for name, rate in rates.items():
        print(f"{name:6s} {args.env}: {rate:8.1f} training steps/s ({args.steps} steps, 1 torch thread)")
    print(f"HAC / HRL2E: {rates['HAC'] / rates['HRL2E']:.2f}")


if __name__ == "__main__":
    main()
