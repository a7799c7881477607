"""What an agent of the Fig. 3 experiment does: its training statistics over the run, and the goals
and members its final policy uses.

    python scripts/fig3_diagnostics.py --log /tmp/fig3-runs/hrl2e_s1.log --agent /tmp/fig3-runs/hrl2e/<run>/<env>.zip \\
        --env AntMazeHRL2E --out docs/results/fig3/hrl2e_seed1

- ``<out>_train.csv``: from the training run's console log (SB3's table, printed every
  ``log_interval`` episodes), one row per table: ``step`` and every ``train/`` and ``rollout/`` value
  (``low/member_<k>_chosen``: share of segments each member ran; ``gates/loss`` (Eq. 15);
  ``high/correction_changed``: share of high-level samples whose goal the off-policy correction
  replaced (Eq. 10/11); ``rollout/low_level_intrinsic_return`` (Eq. 8)). A run continued from a
  checkpoint with ``-i`` is joined: ``--log`` takes its logs in order (or one log the commands were
  appended to, each starting with the zoo's banner), ``--resumed-at`` the step of the checkpoint
  each continuation started from (its ``rl_model_<step>_steps.zip``); what a command logged past
  the checkpoint the next one took up was discarded with the run's state, and is dropped.
- ``<out>_goals.json`` (HRL2E and HIRO agents; HAC's are refused before anything is written): the
  final agent's goals over ``--episodes`` deterministic episodes under the ``hrl2e`` protocol: the
  mean of ``|g_i| / bound_i`` per goal dimension, the share of goals with a coordinate at its bound
  (within 1 %), and the share of segments each member ran.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
from pathlib import Path

import numpy as np

from sb3_hrl2e.common.safe_load import read_agent_data

#: the algorithms whose agents issue relative goals g (``sb3_hrl2e.zoo.trajectories``' ``relative_goals``)
GOAL_ALGORITHMS = ("HRL2E", "HIRO")
ROW = re.compile(r"^\|\s+(\S+)\s+\|\s+(\S+)\s+\|$")
SECTION = re.compile(r"^\|\s(\S+)/\s+\|\s+\|$")
#: the line the zoo's ``train`` begins with (``========== <env id> ==========``)
BANNER = "=========="


def training_parts(log: Path) -> list[list[dict[str, float]]]:
    """The SB3 console tables of ``log`` (``section/key`` -> value), one list per training command
    the log holds (each begins with the zoo's ``==========`` banner); commands that logged no table
    (a failed start) are left out."""
    parts, current, section = [[]], {}, ""
    for line in log.read_text().splitlines():
        if line.startswith(BANNER) and parts[-1]:
            parts.append([])
        if line.startswith("-----"):
            if "time/total_timesteps" in current:
                parts[-1].append(current)
            current = {}
        elif match := SECTION.match(line):
            section = match.group(1)
        elif match := ROW.match(line):
            try:
                current[f"{section}/{match.group(1)}"] = float(match.group(2))
            except ValueError:
                pass
    return [part for part in parts if part]


def join_continuations(parts: list[list[dict[str, float]]], resumed_at: list[int]) -> list[dict[str, float]]:
    """The tables of a run from its ``parts``, each after the first continued from a checkpoint at
    the step ``resumed_at`` gives it (in order): what came before past that step is dropped.

    :raises ValueError: unless there is one checkpoint step per continuation, each before the
        continuation's first table
    """
    if len(parts) - 1 != len(resumed_at):
        n = len(parts) - 1
        raise ValueError(f"the logs hold {len(parts)} training commands ({n} continuation{'s' * (n != 1)} from a checkpoint), "
                         f"but --resumed-at gives {len(resumed_at)} checkpoint steps: give one per continuation, in order")
    joined = list(parts[0])
    for part, checkpoint in zip(parts[1:], resumed_at):
        first = int(part[0]["time/total_timesteps"])
        if first <= checkpoint:
            raise ValueError(f"a continuation's first table logs step {first}, not past its checkpoint at {checkpoint}: "
                             "is --resumed-at in the order of the continuations?")
        joined = [t for t in joined if t["time/total_timesteps"] <= checkpoint] + part
    return joined


def write_training_csv(tables: list[dict[str, float]], path: Path) -> None:
    keys = sorted({k for t in tables for k in t if k.startswith(("train/", "rollout/"))})
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["step", *keys])
        for table in tables:
            writer.writerow([int(table["time/total_timesteps"]), *[table.get(k, "") for k in keys]])
    print(f"wrote {path} ({len(tables)} rows)")


def goal_statistics(agent: Path, env_id: str, episodes: int, seed: int) -> dict:
    """Relative goals issued and members chosen by the deterministic policy of ``agent``."""
    from sb3_hrl2e.common.evaluation import make_evaluation_env
    from sb3_hrl2e.zoo.cli import load_model
    from sb3_hrl2e.zoo.trajectories import play

    _, model = load_model(agent, env=env_id)
    env = make_evaluation_env(env_id, "hrl2e")
    played = play(model, env, episodes, seed, "hrl2e")
    env.close()
    relative = np.abs(np.concatenate([t.relative_goals for t in played])) / np.asarray(model.goal_bound, dtype=float)
    counts = np.bincount(np.concatenate([t.members for t in played]), minlength=model.n_low_level_policies)
    return {
        "agent": agent.name, "episodes": episodes, "goals": len(relative), "bound": list(model.goal_bound),
        "mean_abs_goal_over_bound": relative.mean(axis=0).round(3).tolist(),
        "share_at_bound": float((relative >= 0.99).any(axis=1).mean().round(3)),
        "member_share": (counts / counts.sum()).round(3).tolist(),
    }


def main() -> None:
    import envs

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--log", type=Path, nargs="+", required=True,
                        help="the training run's console output: its logs in order where it was continued with -i")
    parser.add_argument("--resumed-at", type=int, nargs="*", default=[],
                        help="the checkpoint step each continuation started from, in order (default: none)")
    parser.add_argument("--agent", type=Path, help="the final agent .zip (default: no goal statistics)")
    parser.add_argument("--env", default="AntMazeHRL2E")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=10_000)
    parser.add_argument("--out", type=Path, required=True, help="output path prefix")
    args = parser.parse_args()
    if args.agent and read_agent_data(args.agent).get("algorithm_name") not in GOAL_ALGORITHMS:
        parser.error(f"--agent {args.agent}: goal statistics are of relative goals g and of the members that ran "
                     f"them, which {' and '.join(GOAL_ALGORITHMS)} issue; HAC's subgoals are absolute states "
                     "(run without --agent; `sb3-hrl2e trajectories --goals` draws them)")
    try:
        tables = join_continuations([part for log in args.log for part in training_parts(log)], args.resumed_at)
    except ValueError as error:
        parser.error(str(error))
    write_training_csv(tables, Path(f"{args.out}_train.csv"))
    if args.agent:
        stats = goal_statistics(args.agent, envs.resolve_env_id(args.env), args.episodes, args.seed)
        Path(f"{args.out}_goals.json").write_text(json.dumps(stats, indent=2) + "\n")
        print(json.dumps(stats))


if __name__ == "__main__":
    main()
