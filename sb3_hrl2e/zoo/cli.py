"""sb3-hrl2e: train (the rl-zoo launcher), sweep (on Ray Tune), evaluate, plot, compare, video, trajectories and slim for HRL2E, HIRO and HAC.

    sb3-hrl2e train --algo hrl2e --env hrl2e/AntMaze-v0 -n 10000 --eval-freq 5000 --eval-episodes 2 --progress
    sb3-hrl2e sweep --algos hrl2e hiro --envs AntMazeHRL2E --seeds 0 1 2 -f logs   # 6 trials on Ray Tune
    sb3-hrl2e evaluate --algo hrl2e --env hrl2e/AntMaze-v0 -f logs -n 5            # the latest zoo run
    sb3-hrl2e evaluate logs/hrl2e/hrl2e-AntMaze-v0_1/hrl2e-AntMaze-v0.zip -n 20     # or a given .zip
    sb3-hrl2e plot -f logs --env hrl2e/AntMaze-v0 --algos hrl2e hiro -o docs/fig3_antmaze --ci
    sb3-hrl2e compare -f logs --env hrl2e/AntMaze-v0 --algos hrl2e hiro --at 200000 300000 --out fig3_stats
    MUJOCO_GL=egl sb3-hrl2e video --algo hrl2e --env hrl2e/AntMaze-v0 -f logs -o antmaze.mp4
    sb3-hrl2e trajectories --algo hrl2e --env hrl2e/AntMaze-v0 -f logs -n 10 --goals -o antmaze_paths
    sb3-hrl2e slim logs/hrl2e/hrl2e-AntMaze-v0_1/hrl2e-AntMaze-v0.zip -o agents/hrl2e.zip  # an agent to play

sb3-hrl2e train --help lists the training options.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Optional, Sequence


def _infer_algo(path: Path) -> str:
    """The algorithm of a model in the zoo's layout ``<folder>/<algo>/<env>_<run>/<file>.zip``, or
    elsewhere (``agents/``) the one that saved it (``algorithm_name`` in its JSON data, read
    without unpickling anything)."""
    from sb3_hrl2e.common.safe_load import read_agent_data
    from sb3_hrl2e.zoo.register import ALGORITHMS, algo_named

    for part in reversed(path.resolve().parts[:-1]):
        if part in ALGORITHMS:
            return part
    try:
        saved_by = read_agent_data(path).get("algorithm_name")
    except ValueError:
        saved_by = None
    if (algo := algo_named(saved_by)) is not None:
        return algo
    raise ValueError(f"cannot tell the algorithm of {path} from its folders nor its data: pass --algo, one of {sorted(ALGORITHMS)}")


def _infer_env(path: Path) -> str:
    """The env id in the zoo's ``args.yml`` next to a model (``<run>/<env name>/args.yml``)."""
    from sb3_hrl2e.zoo.register import read_run_file

    for args_path in sorted(path.resolve().parent.glob("*/args.yml")):
        loaded = read_run_file(args_path)
        if loaded.get("env"):
            return str(loaded["env"])
    raise ValueError(f"no zoo args.yml next to {path} names the env: pass --env (e.g. hrl2e/AntMaze-v0)")


def latest_model(folder: str, algo: str, env: str, exp_id: int = 0, best: bool = False) -> Path:
    """The zoo's model of run ``exp_id`` (0: the latest run that has one) of ``algo`` on ``env``
    under ``folder``: ``<folder>/<algo>/<env name>_<id>/<env name>.zip`` (``best_model.zip`` with
    ``best``). Run folders without that file (a run stopped early) are skipped."""
    import envs
    from sb3_hrl2e.zoo import register

    register.check_algo(algo)
    name = envs.resolve_env_id(env).replace("/", "-")
    file_name = "best_model.zip" if best else f"{name}.zip"
    runs = {}
    for run in Path(folder, algo).glob(f"{name}_*"):
        suffix = run.name[len(name) + 1:]
        if suffix.isdigit() and (run / file_name).is_file():
            runs[int(suffix)] = run
    if not runs:
        raise ValueError(f"no run of {algo} on {name} with a {file_name} under {Path(folder, algo)}: "
                         f"train one with `sb3-hrl2e train --algo {algo} --env {env} -f {folder}`"
                         + (" and --eval-freq (best_model.zip is written by evaluations)" if best else ""))
    exp_id = exp_id or max(runs)
    if exp_id not in runs:
        raise ValueError(f"run {exp_id} of {algo} on {name} has no {file_name}; runs that have one: {sorted(runs)}")
    return runs[exp_id] / file_name


def _model_from_args(args: argparse.Namespace) -> tuple[Path, Optional[str], Optional[str]]:
    """(model path, algo, env) from ``model`` or from ``-f/--algo/--env/--exp-id`` (the zoo's lookup)."""
    if args.model:
        return Path(args.model), args.algo, args.env
    if not (args.algo and args.env):
        raise ValueError("give a model .zip, or --algo and --env (with -f and --exp-id) to take a zoo run")
    return latest_model(args.folder, args.algo, args.env, args.exp_id, args.load_best), args.algo, args.env


PROTOCOL_HELP = ("the evaluations of this protocol (evaluations_<protocol>.npz, or evaluations.npz where it was the "
                 "run's primary one); default: each run's evaluations.npz")
SAFE_HELP = ("load the agent without unpickling anything from it (the default: these commands need only its weights, "
             "spaces and settings, which safe loading restores exactly); --no-safe: SB3's load, for files you trust "
             "that safe loading refuses (a custom schedule or policy class)")


def load_model(path: str | os.PathLike, algo: Optional[str] = None, safe: bool = True, env: Optional[str] = None):
    """``(algo, model)`` of a saved ``.zip``; ``algo`` defaults to the one in its zoo folder path.

    :param safe: ``load(..., safe=True)``, which runs no code from the file (the default of every
        command: who wrote a file cannot be told from where it lies, and evaluating, watching or
        drawing an agent loses nothing by it)
    :param env: the task's env id, given to a safe load to rebuild what older files pickled
    """
    from sb3_hrl2e.zoo import register
    from sb3_hrl2e.common.wrappers import make_goal_conditioned_env

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no model file {path}")
    algo = algo or _infer_algo(path)
    task = {"env": make_goal_conditioned_env(env)} if safe and env else {}
    return algo, register.check_algo(algo).load(path, device="cpu", safe=safe, **task)


def evaluate(path: str | os.PathLike, algo: Optional[str] = None, env: Optional[str] = None, n_episodes: int = 20,
             seed: int = 10_000, max_episode_steps: Optional[int] = None, json_path: Optional[str] = None,
             protocol: str = "hrl2e", safe: bool = True) -> dict:
    """Deterministic success rate, with its 95% Wilson interval over the episodes
    (:func:`sb3_hrl2e.zoo.metrics.success_interval`), and return over ``n_episodes`` under an
    evaluation ``protocol`` (:data:`sb3_hrl2e.common.evaluation.PROTOCOLS`; ``max_episode_steps``
    overrides its horizon); printed, written as JSON (default: ``<model>.evaluation.json``), and
    returned as a dict. On a task with a movable block (AntPush, AntFall) also where the block ended:
    per episode ``block_distances`` (from its start), ``block_moved`` (it left its cell) and
    ``block_displacements`` (its (x, y) from its start), their ``mean_block_distance`` and
    ``block_moved_share``. The JSON's ``machine`` records the CPU and kernel
    settings the episodes were computed with (:func:`sb3_hrl2e.common.machine.machine_info`): the
    same seeds replay the same returns only on the same kernels."""
    from sb3_hrl2e.common.evaluation import evaluate_success, get_protocol, make_evaluation_env
    from sb3_hrl2e.common.machine import machine_info
    from sb3_hrl2e.common.progress import progress
    from sb3_hrl2e.zoo.metrics import CONFIDENCE, success_interval

    get_protocol(protocol)

    path = Path(path)
    env = env or _infer_env(path)
    algo, model = load_model(path, algo, safe, env)
    eval_env = make_evaluation_env(env, protocol, **({"max_episode_steps": max_episode_steps} if max_episode_steps else {}))
    horizon = eval_env.spec.max_episode_steps if eval_env.spec else None
    with progress(total=n_episodes, desc=f"evaluating {path.name}", unit="episode") as bar:
        result = evaluate_success(model, eval_env, n_episodes=n_episodes, seed=seed, deterministic=True, protocol=protocol,
                                  progress=bar)
    eval_env.close()
    rate = success_interval(result.successes)
    report = {
        "model": str(path), "algo": algo, "env": env, "n_episodes": n_episodes, "protocol": protocol, "max_episode_steps": horizon,
        "seed": seed, "success_rate": result.success_rate,
        "success_interval": {"method": "wilson", "confidence": CONFIDENCE, "low": rate.low, "high": rate.high},
        "mean_return": result.mean_return, "successes": result.successes, "returns": result.returns, "lengths": result.lengths,
        "machine": machine_info(),
    }
    block = ""
    if result.block_distances:
        report |= {"mean_block_distance": result.mean_block_distance, "block_moved_share": result.block_moved_share,
                   "block_distances": result.block_distances, "block_moved": result.block_moved,
                   "block_displacements": [list(xy) for xy in result.block_displacements]}
        block = (f", the block {result.mean_block_distance:.2f} from its start on average, out of its cell in "
                 f"{sum(result.block_moved)} of {n_episodes}")
    json_path = json_path or str(path.with_suffix(".evaluation.json"))
    with open(json_path, "w") as f:
        json.dump(report, f, indent=2)
    print(f"{algo} on {env}, {n_episodes} deterministic episodes of at most {horizon} steps ({protocol!r} protocol): "
          f"success rate {result.success_rate:.2f} [{rate.low:.2f}, {rate.high:.2f}] ({sum(result.successes)} of {n_episodes}, "
          f"95% Wilson interval), mean return {result.mean_return:.1f}{block} (written to {json_path})")
    return report


def video(path: str | os.PathLike, out: str, algo: Optional[str] = None, env: Optional[str] = None,
          n_steps: int = 500, seed: int = 0, fps: int = 30, safe: bool = True, camera: str = "follow") -> int:
    """Record one deterministic episode of a saved model with the target and subgoal markers from
    ``camera`` (:data:`sb3_hrl2e.zoo.video.CAMERAS`); returns the number of frames the written file holds."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    from sb3_hrl2e.zoo.video import count_frames, record_episode

    path = Path(path)
    env = env or _infer_env(path)
    algo, model = load_model(path, algo, safe, env)
    from sb3_hrl2e.common.evaluation import make_evaluation_env

    render_env = make_evaluation_env(env, "hiro", max_episode_steps=n_steps, render_mode="rgb_array")
    n_rendered = record_episode(model, render_env, out, n_steps=n_steps, seed=seed, fps=fps, camera=camera)
    render_env.close()
    n_frames = count_frames(out)
    merged = f"; {n_rendered} rendered, identical consecutive frames merged" if n_frames != n_rendered else ""
    print(f"wrote {out} ({n_frames} frames{merged})")
    return n_frames


def checkpoint_in(run: Path, step: Optional[int]) -> Path:
    """The agent of a zoo run folder: the final ``<env name>.zip``, or with ``step`` the zoo's
    ``--save-freq`` checkpoint ``rl_model_<step>_steps.zip``."""
    if step is not None:
        path = run / f"rl_model_{step}_steps.zip"
        if not path.is_file():
            steps = sorted(int(p.name.split("_")[2]) for p in run.glob("rl_model_*_steps.zip"))
            raise ValueError(f"{run} has no checkpoint at step {step}; it has {steps or 'none'} (train with --save-freq)")
        return path
    finals = [p for p in run.glob("*.zip") if p.name != "best_model.zip" and not p.name.startswith("rl_model_")]
    if len(finals) != 1:
        raise ValueError(f"{run} holds no single final agent .zip (found {[p.name for p in finals]}): pass the .zip or --step")
    return finals[0]


def trajectories(path: str | os.PathLike, out: str, algo: Optional[str] = None, env: Optional[str] = None,
                 n_episodes: int = 10, seed: int = 10_000, protocol: str = "hrl2e", goals: bool = False,
                 step: Optional[int] = None, max_episode_steps: Optional[int] = None, safe: bool = True) -> int:
    """Draw the torso paths of ``n_episodes`` deterministic episodes of a saved agent (a ``.zip``,
    or a zoo run folder with ``step`` picking a checkpoint) on the task's map: ``<out>.png`` and
    ``<out>.svg`` (``max_episode_steps`` overrides the protocol's horizon). Returns the number of paths drawn."""
    from sb3_hrl2e.common.evaluation import make_evaluation_env
    from sb3_hrl2e.common.progress import progress
    from sb3_hrl2e.zoo.trajectories import play, plot_trajectories

    path = Path(path)
    if path.is_dir():
        path = checkpoint_in(path, step)
    env = env or _infer_env(path)
    algo, model = load_model(path, algo, safe, env)
    eval_env = make_evaluation_env(env, protocol, **({"max_episode_steps": max_episode_steps} if max_episode_steps else {}))
    if not hasattr(eval_env.unwrapped, "maze_map"):
        raise ValueError(f"trajectories draws the ant tasks' maps ({env} has no maze_map)")
    with progress(total=n_episodes, desc=f"playing {path.name}", unit="episode") as bar:
        played = play(model, eval_env, n_episodes, seed, protocol, progress=bar)
    n_success = sum(t.success for t in played)
    title = f"{algo} on {env} ({path.name}): {n_success}/{n_episodes} successes, {protocol!r} protocol"
    parts = plot_trajectories(played, eval_env.unwrapped, out, title, goals)
    eval_env.close()
    print(f"wrote {out}.png and {out}.svg ({len(parts['paths'])} paths, {n_success} successes)")
    return len(parts["paths"])


def compare(folder: str, env: str, algos: Sequence[str], steps: Sequence[int], protocols: Optional[Sequence[str]],
            after_warmup: bool, out: str) -> dict[str, list[dict]]:
    """``sb3-hrl2e compare`` (:mod:`sb3_hrl2e.zoo.compare`): print the tables and write them as CSV;
    returns them."""
    import envs
    from sb3_hrl2e.zoo import register
    from sb3_hrl2e.zoo.compare import compare as compare_runs
    from sb3_hrl2e.zoo.compare import format_tables, write_tables

    for algo in algos:
        register.check_algo(algo)
    tables = compare_runs(folder, envs.resolve_env_id(env), algos, steps, protocols or [None], after_warmup)
    print(format_tables(tables))
    print("wrote " + ", ".join(str(path) for path in write_tables(tables, out).values()))
    return tables


def slim(path: str | os.PathLike, out: str | os.PathLike, algo: Optional[str] = None, env: Optional[str] = None,
         safe: bool = True) -> tuple[int, int]:
    """Save the agent at ``path`` for playing to ``out`` (``save(out, for_playing=True)``,
    :mod:`sb3_hrl2e.common.playing`); returns the sizes in bytes of both files."""
    path, out = Path(path), Path(out)
    algo, model = load_model(path, algo, safe, env)
    model.save(out, for_playing=True)
    out = out if out.suffix else out.with_name(f"{out.name}.zip")
    sizes = path.stat().st_size, out.stat().st_size
    print(f"wrote {out} ({sizes[1] / 1e6:.1f} MB, from {sizes[0] / 1e6:.1f} MB): {algo}'s actors"
          + (", Gates" * (getattr(model.policy, "gates", None) is not None)) + " and settings for evaluate, video and trajectories; "
          "learn refuses it (no critics, target networks or optimizer states)")
    return sizes


def build_parser() -> argparse.ArgumentParser:
    from sb3_hrl2e.common.evaluation import PROTOCOLS
    from sb3_hrl2e.zoo.video import CAMERAS
    from sb3_hrl2e.zoo.register import ALGORITHMS

    parser = argparse.ArgumentParser(prog="sb3-hrl2e", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("train", help="rl-zoo's train with our algorithms and configs (every rl_zoo3.train option)", add_help=False)
    sub.add_parser("sweep", help="a grid of zoo runs (algos x envs x seeds) on Ray Tune, local or on a cluster, resumable",
                   add_help=False)

    ev = sub.add_parser("evaluate", help="success rate and return of a saved .zip")
    ev.add_argument("model", nargs="?", help="a saved .zip (default: the zoo run given by -f/--algo/--env/--exp-id)")
    ev.add_argument("-f", "--folder", default="logs", help="the zoo's log folder (without a model path)")
    ev.add_argument("--exp-id", type=int, default=0, help="zoo run id (0: the latest)")
    ev.add_argument("--load-best", action="store_true", help="the run's best_model.zip")
    ev.add_argument("--algo", help=f"one of {sorted(ALGORITHMS)} (default: from the zoo folder path)")
    ev.add_argument("--env", help="env id or short name (default: from the zoo's args.yml next to the model)")
    ev.add_argument("-n", "--n-episodes", type=int, default=20)
    ev.add_argument("--seed", type=int, default=10_000, help="seed of the first episode")
    ev.add_argument("--protocol", default="hrl2e", choices=sorted(PROTOCOLS),
                    help="hrl2e: the task's training horizon, success at any step (HRL2E paper); hiro: 500 steps, "
                    "success at the last step (HIRO paper); authors-replan: as hrl2e with a new goal and member at "
                    "every step (the HRL2E authors' evaluate())")
    ev.add_argument("--max-episode-steps", type=int, default=0, help="override the protocol's horizon (0: the protocol's)")
    ev.add_argument("--json", help="where to write the result (default: <model>.evaluation.json)")
    ev.add_argument("--safe", action=argparse.BooleanOptionalAction, default=True, help=SAFE_HELP)

    pl = sub.add_parser("plot", help="Fig. 3: success rate vs steps from the zoo's evaluations.npz")
    pl.add_argument("-f", "--folder", default="logs", help="the zoo's log folder")
    pl.add_argument("--env", default="hrl2e/AntMaze-v0")
    pl.add_argument("--algos", nargs="+", default=sorted(ALGORITHMS))
    pl.add_argument("-o", "--out", default="success_rate", help="output path without suffix (.png and .svg)")
    pl.add_argument("--title")
    pl.add_argument("--after-warmup", action="store_true",
                    help="x-axis: steps after each run's random warm-up (learning_starts in its config.yml), "
                    "the HRL2E paper's Fig. 3 axis; default: environment steps since the start")
    pl.add_argument("--protocol", choices=sorted(PROTOCOLS), help=PROTOCOL_HELP)
    pl.add_argument("--ci", action="store_true",
                    help="band: the 95%% bootstrap confidence interval of the mean over seeds (Agarwal et al. 2021); "
                    "default: +-1 std")

    co = sub.add_parser("compare", help="mean and IQM over seeds with 95%% bootstrap CIs, P(X > Y) and each seed's first "
                        "success, at given steps (Agarwal et al. 2021)")
    co.add_argument("-f", "--folder", default="logs", help="the zoo's log folder")
    co.add_argument("--env", default="hrl2e/AntMaze-v0")
    co.add_argument("--algos", nargs="+", required=True, help="two or more algorithms")
    co.add_argument("--at", nargs="+", type=int, required=True, metavar="STEP",
                    help="steps to compare at, in plot's x-axis units (see --after-warmup); every run needs an "
                    "evaluation at exactly each")
    co.add_argument("--after-warmup", action="store_true",
                    help="steps count after each run's random warm-up (learning_starts), as plot --after-warmup")
    co.add_argument("--protocol", nargs="+", choices=sorted(PROTOCOLS),
                    help=PROTOCOL_HELP + "; several: one set of rows each")
    co.add_argument("-o", "--out", required=True,
                    help="output path without suffix: <out>.csv, <out>_improvement.csv, <out>_first_success.csv")

    vi = sub.add_parser("video", help="MP4/GIF of an episode with target and subgoal markers")
    vi.add_argument("model", nargs="?", help="a saved .zip (default: the zoo run given by -f/--algo/--env/--exp-id)")
    vi.add_argument("-f", "--folder", default="logs", help="the zoo's log folder (without a model path)")
    vi.add_argument("--exp-id", type=int, default=0, help="zoo run id (0: the latest)")
    vi.add_argument("--load-best", action="store_true", help="the run's best_model.zip")
    vi.add_argument("-o", "--out", default="episode.mp4", help=".mp4 or .gif")
    vi.add_argument("--algo")
    vi.add_argument("--env")
    vi.add_argument("-n", "--n-steps", type=int, default=500)
    vi.add_argument("--seed", type=int, default=0)
    vi.add_argument("--fps", type=int, default=30)
    vi.add_argument("--camera", default="follow", choices=CAMERAS,
                    help="follow (the default, since a video is for watching how the ant walks): tracks the torso "
                    "from above and behind, close enough that the legs show, looking from the start towards the "
                    "target; top: the whole maze from above, as in the task pictures, where the ant is a few pixels "
                    "wide (where it goes is better drawn by trajectories)")
    vi.add_argument("--safe", action=argparse.BooleanOptionalAction, default=True, help=SAFE_HELP)

    tr = sub.add_parser("trajectories", help="the torso paths of evaluation episodes on the task's top-down map (PNG, SVG)")
    tr.add_argument("model", nargs="?", help="a saved .zip or a zoo run folder (default: the run given by -f/--algo/--env/--exp-id)")
    tr.add_argument("-f", "--folder", default="logs", help="the zoo's log folder (without a model path)")
    tr.add_argument("--exp-id", type=int, default=0, help="zoo run id (0: the latest)")
    tr.add_argument("--load-best", action="store_true", help="the run's best_model.zip")
    tr.add_argument("--step", type=int, help="with a run folder: its checkpoint rl_model_<step>_steps.zip")
    tr.add_argument("-o", "--out", default="trajectories", help="output path without suffix (.png and .svg)")
    tr.add_argument("--algo")
    tr.add_argument("--env")
    tr.add_argument("-n", "--n-episodes", type=int, default=10)
    tr.add_argument("--seed", type=int, default=10_000, help="seed of the first episode")
    tr.add_argument("--protocol", default="hrl2e", choices=sorted(PROTOCOLS), help="how the agent acts and the episodes end")
    tr.add_argument("--max-episode-steps", type=int, default=0, help="override the protocol's horizon (0: the protocol's)")
    tr.add_argument("--goals", action="store_true", help="mark the high level's goals f(s) + g where they were issued")
    tr.add_argument("--safe", action=argparse.BooleanOptionalAction, default=True, help=SAFE_HELP)

    sl = sub.add_parser("slim", help="an agent for playing: a copy of a .zip with its actors and Gates, without what only "
                        "learning needs (critics, target networks, optimizer states)")
    sl.add_argument("model", help="a saved .zip")
    sl.add_argument("-o", "--out", required=True, help="the agent for playing (.zip), e.g. agents/hrl2e.zip")
    sl.add_argument("--algo", help=f"one of {sorted(ALGORITHMS)} (default: from the zoo folder path or the file)")
    sl.add_argument("--env", help="env id, for a safe load of files older than safe loading")
    sl.add_argument("--safe", action=argparse.BooleanOptionalAction, default=True, help=SAFE_HELP)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "train":
        from sb3_hrl2e.zoo.train import main as train_main

        return train_main(argv[1:])
    if argv and argv[0] == "sweep":
        from sb3_hrl2e.zoo.sweep import main as sweep_main

        return sweep_main(argv[1:])
    args = build_parser().parse_args(argv)
    try:
        if args.command == "evaluate":
            evaluate(*_model_from_args(args), args.n_episodes, args.seed, args.max_episode_steps or None, args.json, args.protocol,
                     args.safe)
        elif args.command == "plot":
            import envs
            from sb3_hrl2e.zoo import register
            from sb3_hrl2e.zoo.plots import plot_success

            for algo in args.algos:
                register.check_algo(algo)
            import matplotlib.pyplot as plt

            plt.close(plot_success(args.folder, envs.resolve_env_id(args.env), args.algos, args.out, args.title,
                                   args.after_warmup, args.protocol, args.ci))  # a command run in a loop keeps none open
        elif args.command == "compare":
            compare(args.folder, args.env, args.algos, args.at, args.protocol, args.after_warmup, args.out)
        elif args.command == "video":
            path, algo, env = _model_from_args(args)
            video(path, args.out, algo, env, args.n_steps, args.seed, args.fps, args.safe, args.camera)
        elif args.command == "trajectories":
            path, algo, env = _model_from_args(args)
            if args.step is not None and path.suffix == ".zip":
                path = path.parent  # the checkpoint of that zip's run folder
            trajectories(path, args.out, algo, env, args.n_episodes, args.seed, args.protocol, args.goals, args.step,
                         args.max_episode_steps or None, args.safe)
        elif args.command == "slim":
            slim(args.model, args.out, args.algo, args.env, args.safe)
    except (ValueError, FileNotFoundError) as error:
        raise SystemExit(f"error: {error}") from None


if __name__ == "__main__":
    main()
