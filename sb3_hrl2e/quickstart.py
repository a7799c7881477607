"""Train HRL2E on AntMaze for a short budget with a progress bar, save the ``.zip``, evaluate it.

    python -m sb3_hrl2e.quickstart [--env AntMaze] [--steps 10000] [--out hrl2e_antmaze.zip]

The default budget (1e4 steps, a few minutes on two cores) shows the pipeline end to end; the
paper's runs use 1e6 steps, where HRL2E first succeeds on AntMaze at about 1e5.
"""

from __future__ import annotations

import argparse

from sb3_hrl2e import HRL2E
from sb3_hrl2e.common.evaluation import evaluate_success
from sb3_hrl2e.common.wrappers import make_goal_conditioned_env


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Train HRL2E for a short budget, save it and evaluate it.")
    parser.add_argument("--env", default="AntMaze", help="AntMaze, AntPush or a gymnasium id")
    parser.add_argument("--steps", type=int, default=10_000, help="environment steps of training")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="hrl2e_antmaze.zip", help="where the trained agent is saved")
    parser.add_argument("--eval-episodes", type=int, default=5)
    args = parser.parse_args(argv)

    model = HRL2E(args.env, seed=args.seed, verbose=1)
    model.learn(total_timesteps=args.steps, progress_bar=True)
    model.save(args.out)
    print(f"saved {args.out}")

    eval_env = make_goal_conditioned_env(args.env, max_episode_steps=500)
    result = evaluate_success(HRL2E.load(args.out), eval_env, n_episodes=args.eval_episodes, seed=10_000)
    print(f"{args.eval_episodes} evaluation episodes of at most 500 steps: success rate {result.success_rate:.2f}, "
          f"mean return {result.mean_return:.1f}")

if __name__ == "__main__":
    main()
