"""Raw environment step rate (steps/s, random actions) of our HIRO tasks next to gymnasium-robotics.

Run: ``python benchmarks/env_step_rate.py [--steps N]``. Every env is measured in the same process,
one after the other, with resets at episode ends counted in the time.
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import gymnasium_robotics

import envs  # noqa: F401  (registers the hrl2e/ ids)

gymnasium.register_envs(gymnasium_robotics)

ENV_IDS = ["hrl2e/AntMaze-v0", "hrl2e/AntPush-v0", "AntMaze_UMaze-v5"]


def step_rate(env_id: str, steps: int, seed: int = 0) -> float:
    """Steps per second of ``env_id`` over ``steps`` random-action steps."""
    env = gymnasium.make(env_id)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def main() -> None:
    """Measure every env and print a table with ratios to the gymnasium-robotics baseline."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=5000, help="steps per environment")
    args = parser.parse_args()
    rates = {env_id: step_rate(env_id, args.steps) for env_id in ENV_IDS}
    baseline = rates[ENV_IDS[-1]]
    print(f"{'env':<22} {'steps/s':>10} {'vs ' + ENV_IDS[-1]:>22}")
    for env_id, rate in rates.items():
        print(f"{env_id:<22} {rate:>10.0f} {rate / baseline:>21.2f}x")


if __name__ == "__main__":
    main()
