"""The time of one periodic evaluation on the paper's task: 20 episodes one at a time
(``evaluate_success``, as the zoo's ``EvalCallback`` plays them) against the 20 played together, one
batched ``predict`` per step (``evaluate_success_batched``, what ``sb3-hrl2e train`` does), for
each protocol the zoo evaluates, side by side in one run.

    python benchmarks/evaluation.py [--episodes 20] [--steps 1500] [--threads 1]

The agent is the zoo's HRL2E preset for ``hrl2e/AntMazeHRL2E-v0``, untrained (no episode ends
early, so every episode runs the full horizon: the worst case, and the case of the runs' first
evaluations).
"""

from __future__ import annotations

import argparse
import time

import torch as th

import envs
from sb3_hrl2e.zoo import register
from sb3_hrl2e.common.evaluation import evaluate_success, evaluate_success_batched, make_evaluation_env

ENV_ID = "hrl2e/AntMazeHRL2E-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--steps", type=int, default=1500, help="episode horizon (the task's: 1500)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--algo", default="hrl2e", choices=["hrl2e", "hiro"])
    args = parser.parse_args()
    th.set_num_threads(args.threads)
    entry = register.entry_for(register.load_config(register.config_path(args.algo)), ENV_ID)
    model = register.build_model(args.algo, envs.resolve_env_id(ENV_ID), entry)
    n = args.episodes
    print(f"{args.algo} preset on {ENV_ID}, {n} episodes of {args.steps} steps, {args.threads} thread(s)")
    print(f"{'protocol':16s} {'one at a time':>14s} {'batched':>9s} {'speed-up':>9s}")
    for protocol in ("hrl2e", "authors-replan"):
        kwargs = {"max_episode_steps": args.steps}
        env = make_evaluation_env(ENV_ID, protocol, **kwargs)
        batch = [make_evaluation_env(ENV_ID, protocol, **kwargs) for _ in range(n)]
        start = time.perf_counter()
        one = evaluate_success(model, env, n, seed=0, protocol=protocol)
        sequential = time.perf_counter() - start
        start = time.perf_counter()
        together = evaluate_success_batched(model, batch, seed=0, protocol=protocol)
        batched = time.perf_counter() - start
        assert one.lengths == together.lengths, (one.lengths, together.lengths)
        print(f"{protocol:16s} {sequential:12.1f} s {batched:7.1f} s {sequential / batched:8.2f}x")


if __name__ == "__main__":
    main()
