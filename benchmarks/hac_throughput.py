"""Training throughput (env steps/s, learning included) of HAC next to HRL2E on AntMaze.

Run: ``python benchmarks/hac_throughput.py [--steps 2000] [--learning-starts 1000] [--env AntMaze]``.
Both algorithms run in the same process with one torch thread and their default networks
(300-300), batch 100 and update schedule: each first collects ``--learning-starts`` random steps
(not timed), then ``--steps`` training steps are timed. Figures depend on the machine and on what
else runs on it: compare them only within one run.
"""

from __future__ import annotations

import argparse
import time

import torch as th

from sb3_hrl2e import HAC, HRL2E


def training_rate(algo: type, env: str, steps: int, learning_starts: int, seed: int = 0) -> float:
    """Env steps per second of ``algo`` over ``steps`` steps after ``learning_starts`` random ones."""
    model = algo(env, learning_starts=learning_starts, seed=seed)
    model.learn(learning_starts + 1)
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="timed training steps per algorithm")
    parser.add_argument("--learning-starts", type=int, default=1000, help="random warm-up steps (untimed)")
    parser.add_argument("--env", default="AntMaze")
    args = parser.parse_args(argv)
    th.set_num_threads(1)
    rates = {algo.__name__: training_rate(algo, args.env, args.steps, args.learning_starts) for algo in (HRL2E, HAC)}
    for name, rate in rates.items():
        print(f"{name:6s} {args.env}: {rate:8.1f} training steps/s ({args.steps} steps, 1 torch thread)")
    print(f"HAC / HRL2E: {rates['HAC'] / rates['HRL2E']:.2f}")


if __name__ == "__main__":
    main()
