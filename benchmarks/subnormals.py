"""How HRL2E's step time evolves with and without the subnormal handling of ``train()``, side by side.

Run: ``python benchmarks/subnormals.py [--slices 6] [--slice-steps 300] [--threads 1]``.

Two HRL2E agents with the same seed train on AntMaze (300-300 networks, K = 3, learning and Gates
from step 1000). They take turns, one slice of ``--slice-steps`` steps each, so a drifting machine
slows both alike. For the second, ``HierarchicalAlgorithm.train`` runs without
``subnormals_flushed`` and without the periodic ``zero_subnormal_state`` pass. The script prints
ms per env step of every slice for both, and their ratio.
"""

from __future__ import annotations

import argparse
import contextlib
import time
from collections.abc import Iterator

import torch as th

import envs  # noqa: F401 (registers the tasks)
import sb3_hrl2e.common.base as base
from sb3_hrl2e import HRL2E


@contextlib.contextmanager
def subnormals_kept() -> Iterator[None]:
    """``train()`` as it was before the handling: no flush-to-zero, no zeroing pass."""
    flushed, interval = base.subnormals_flushed, base.SUBNORMAL_ZEROING_INTERVAL
    base.subnormals_flushed, base.SUBNORMAL_ZEROING_INTERVAL = contextlib.nullcontext, 2**62
    try:
        yield
    finally:
        base.subnormals_flushed, base.SUBNORMAL_ZEROING_INTERVAL = flushed, interval


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--slices", type=int, default=6, help="measured slices per agent")
    parser.add_argument("--slice-steps", type=int, default=300, help="env steps per slice")
    parser.add_argument("--threads", type=int, default=1, help="torch threads")
    args = parser.parse_args()
    th.set_num_threads(args.threads)
    agents = {name: HRL2E("AntMaze", learning_starts=1000, gate_learning_starts=0, seed=0, device="cpu")
              for name in ("handled", "kept")}
    for name, agent in agents.items():
        with subnormals_kept() if name == "kept" else contextlib.nullcontext():
            agent.learn(1000)
    print(f"torch {th.__version__}, {args.threads} thread(s); ms per env step of each slice")
    print(f"{'steps':>6} {'flushed (ours)':>15} {'kept (before)':>14} {'kept / flushed':>15}")
    for _ in range(args.slices):
        times = {}
        for name, agent in agents.items():
            with subnormals_kept() if name == "kept" else contextlib.nullcontext():
                start = time.perf_counter()
                agent.learn(args.slice_steps, reset_num_timesteps=False)
                times[name] = (time.perf_counter() - start) / args.slice_steps * 1e3
        steps = agents["handled"].num_timesteps
        print(f"{steps:>6} {times['handled']:>15.2f} {times['kept']:>14.2f} {times['kept'] / times['handled']:>14.2f}x",
              flush=True)


if __name__ == "__main__":
    main()
