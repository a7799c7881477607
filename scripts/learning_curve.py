"""Train one algorithm on one task and write its learning curve (the paper's protocol) as CSV.

Every ``--eval-freq`` steps the deterministic policy plays ``--eval-episodes`` episodes on a
separate copy of the task under an evaluation ``--protocol`` (``sb3_hrl2e.common.evaluation``:
``hrl2e``, the default, is the task's horizon with success at any step; ``hiro`` is 500 steps with
success at the last). Each row: step, success rate, mean return, the mean low-level intrinsic
return of the last 100 training segments, and wall-clock seconds.

    python scripts/learning_curve.py --algo hrl2e --env AntMaze --steps 100000 --seed 0 \
        --out docs/results/hrl2e_antmaze_seed0.csv
"""

from __future__ import annotations

import argparse
import csv
import pathlib
import time

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import configure

import envs
from sb3_hrl2e import HIRO, HRL2E
from sb3_hrl2e.common.evaluation import PROTOCOLS, evaluate_success, make_evaluation_env

ALGOS = {"hrl2e": HRL2E, "hiro": HIRO}


class LearningCurve(BaseCallback):
    """Evaluate every ``eval_freq`` steps and append a row to ``path``."""

    FIELDS = ("step", "success_rate", "mean_return", "low_level_intrinsic_return", "seconds")

    def __init__(self, env, path: pathlib.Path, eval_freq: int, n_episodes: int, seed: int, protocol: str):
        super().__init__()
        self.eval_env, self.path, self.eval_freq, self.n_episodes, self.seed = env, path, eval_freq, n_episodes, seed
        self.protocol = protocol
        self.start = time.time()
        with self.path.open("w", newline="") as f:
            csv.writer(f).writerow(self.FIELDS)

    def _on_step(self) -> bool:
        if self.num_timesteps % self.eval_freq == 0:
            result = evaluate_success(self.model, self.eval_env, self.n_episodes, self.seed, protocol=self.protocol)
            success, ret = result.success_rate, result.mean_return
            intrinsic = float(np.mean(self.model._intrinsic_returns)) if self.model._intrinsic_returns else float("nan")
            row = (self.num_timesteps, success, ret, intrinsic, round(time.time() - self.start, 1))
            with self.path.open("a", newline="") as f:
                csv.writer(f).writerow(row)
            print(dict(zip(self.FIELDS, row)), flush=True)
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algo", choices=sorted(ALGOS), default="hrl2e")
    parser.add_argument("--env", default="AntMaze", help=f"one of {sorted(envs.ENV_IDS)} or a gymnasium id")
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-freq", type=int, default=10_000)
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--protocol", choices=sorted(PROTOCOLS), default="hrl2e")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--out", type=pathlib.Path, required=True, help="CSV file; SB3's logs go next to it")
    args = parser.parse_args()

    th.set_num_threads(args.threads)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    model = ALGOS[args.algo](args.env, seed=args.seed, verbose=0)
    model.set_logger(configure(str(args.out.with_suffix("")), ["csv"]))
    eval_env = make_evaluation_env(args.env, args.protocol)
    callback = LearningCurve(eval_env, args.out, args.eval_freq, args.eval_episodes, 10_000 + args.seed, args.protocol)
    model.learn(args.steps, callback=callback)
    model.save(args.out.with_suffix(".zip"))


if __name__ == "__main__":
    main()
