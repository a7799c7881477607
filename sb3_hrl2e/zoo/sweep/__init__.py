"""``sb3-hrl2e sweep`` (= ``python -m sb3_hrl2e.zoo.sweep``): a grid of zoo runs on Ray Tune, one trial
per algorithm, env and seed, on this machine or a Ray cluster, resumable.

    sb3-hrl2e sweep --algos hrl2e hiro hac --envs AntMazeHRL2E AntPush --seeds 0 1 2 3 4 -f logs
    sb3-hrl2e sweep ... -f logs --resume               # after Ctrl-C or a restart: the rest of it
    sb3-hrl2e plot -f logs --env AntMazeHRL2E --algos hrl2e hiro hac --after-warmup

Each trial is ``sb3-hrl2e train --algo A --env E --seed S -f logs <zoo options>`` (every option the
sweep does not know goes to the zoo: ``-n``, ``--eval-freq``, ``--eval-episodes``, ``-params``, ...)
in the zoo's layout, ``logs/<algo>/<env name>_<run>/`` (run ids: :mod:`sb3_hrl2e.zoo.sweep.grid`), so
``sb3-hrl2e plot`` draws it unchanged. Trials report each evaluation (success rate, mean return,
env steps) to Tune, checkpoint the model and replay buffers into Tune every ``--checkpoint-freq``
steps (:mod:`sb3_hrl2e.zoo.sweep.trial`), and are restarted from their latest checkpoint up to
``--max-failures`` times. Every trial ends with an evaluation of its final model. The sweep's
progress (:mod:`sb3_hrl2e.zoo.sweep.progress`, in place of Tune's tables) is a live bar on a terminal
and a few lines in a log. At the end a summary (:mod:`sb3_hrl2e.zoo.sweep.summary`) is printed and
written to ``logs/<name>_summary.csv``.

Local by default (``ray.init()``: trials run side by side on this machine's cores, one each);
``--address`` joins a running cluster (``ray start --head`` on one machine, ``ray start
--address=<head>:6379`` on the others): then ``-f`` and ``--storage-path`` must be folders every
node sees at the same path. Tune keeps the experiment in ``<storage path>/<name>``
(default ``logs/tune/sweep``), which ``--resume`` continues: finished trials are kept, the others
continue from their latest checkpoints.

Needs Ray Tune: ``pip install -e ".[sweep]"``.
"""

from __future__ import annotations

import argparse
import os
import socket
import sys
from pathlib import Path
from typing import Any, Optional, Sequence

from sb3_hrl2e.zoo.sweep.grid import GRID_KEYS, make_config, run_dir, trial_argv, trial_name
from sb3_hrl2e.zoo.sweep.summary import format_table, summarize, write_csv

PAPER_GRID = {"algos": ["hrl2e", "hiro", "hac"], "envs": ["AntMazeHRL2E", "AntPush"], "seeds": [0, 1, 2, 3, 4]}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sb3-hrl2e sweep", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=False,  # --algo, --env and --seed are the zoo's: refused, not read as --algos, ...
    )
    parser.add_argument("--algos", nargs="*", default=PAPER_GRID["algos"], help="default: the paper's three")
    parser.add_argument("--envs", nargs="*", default=PAPER_GRID["envs"],
                        help="env ids or short names (default: the paper's tasks)")
    parser.add_argument("--seeds", nargs="*", type=int, default=PAPER_GRID["seeds"], help="default: 0 1 2 3 4")
    parser.add_argument("-f", "--log-folder", dest="folder", default="logs", help="the zoo's log folder of every trial")
    parser.add_argument("--name", default="sweep", help="the Tune experiment's name (its folder in the storage path)")
    parser.add_argument("--checkpoint-freq", type=int, default=50_000, help="steps between a trial's checkpoints")
    parser.add_argument("--max-failures", type=int, default=3, help="restarts of a crashed trial from its checkpoint")
    parser.add_argument("--cpus-per-trial", type=float, default=1)
    parser.add_argument("--gpus-per-trial", type=float, default=0)
    parser.add_argument("--max-concurrent", type=int, default=None, help="trials at a time (default: as resources allow)")
    parser.add_argument("--address", help="a running Ray cluster (e.g. <head ip>:6379, auto); default: Ray on this machine")
    parser.add_argument("--storage-path", help="where Tune keeps the experiment, a folder (or URI) every node sees "
                        "(default: <log folder>/tune)")
    parser.add_argument("--resume", action="store_true", help="continue the interrupted sweep <storage path>/<name> "
                        "(its grid and zoo options are the saved ones)")
    return parser


def _import_tune() -> Any:
    try:
        from ray import tune
    except ImportError:
        raise SystemExit('error: the sweep needs Ray Tune: pip install -e ".[sweep]"') from None
    return tune


def check_address(address: Optional[str], timeout: float = 5.0) -> None:
    """``ValueError`` unless something listens at ``address`` (``host:port`` or ``ray://host:port``;
    ``auto`` and ``local`` are left to ``ray.init``)."""
    if address is None or address in ("auto", "local"):
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise ValueError(f"--address {address!r}: expected <host>:<port> (e.g. 10.0.0.1:6379), ray://<host>:<port> or auto")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as error:
        raise ValueError(f"no Ray cluster at --address {address} ({error}): start one there with `ray start --head`, "
                         "or leave --address out to run on this machine") from None


def experiment_path(args: argparse.Namespace) -> str:
    """``<storage path>/<name>``; the storage path absolute (Tune's requirement) unless a URI."""
    storage = args.storage_path or os.path.join(args.folder, "tune")
    if "://" not in storage:
        storage = str(Path(storage).resolve())
    return f"{storage.rstrip('/')}/{args.name}"


def _zoo_args(args: argparse.Namespace, zoo_args: Sequence[str]) -> list[str]:
    """The zoo options of every trial: torch gets the trial's CPUs unless ``--num-threads`` says otherwise."""
    if any(arg.split("=", 1)[0] == "--num-threads" for arg in zoo_args):
        return list(zoo_args)
    return [*zoo_args, "--num-threads", str(max(1, int(args.cpus_per_trial)))]


def check_trials(config: dict[str, Any]) -> None:
    """Raise ``ValueError`` where the launcher refuses a cell's ``sb3-hrl2e train`` arguments
    (:func:`~sb3_hrl2e.zoo.sweep.grid.trial_argv`: a ``-params`` key an algorithm does not take, a
    bad value, ...), before any trial starts. Each algorithm and env once: the seed changes nothing
    the launcher checks."""
    from sb3_hrl2e.zoo import train

    for algo in config["algo"]:
        for env_id in config["env"]:
            train.zoo_argv(trial_argv({**config, "algo": algo, "env": env_id, "seed": config["seed"][0]}))


def _tuner(tune: Any, args: argparse.Namespace, config: Optional[dict], path: str, callbacks: Sequence[Any]) -> Any:
    """A new Tuner of the grid in ``config``, or (``config`` None) the saved one at ``path``, its
    files saved by an earlier version upgraded first (:mod:`sb3_hrl2e.zoo.sweep.saved`)."""
    from sb3_hrl2e.zoo.sweep.progress import SweepProgress
    from sb3_hrl2e.zoo.sweep.saved import MOVED, upgrade
    from sb3_hrl2e.zoo.sweep.trial import run_trial

    trainable = tune.with_resources(run_trial, {"cpu": args.cpus_per_trial, "gpu": args.gpus_per_trial})
    if config is None:
        rewritten = upgrade(path)
        if rewritten:
            print(f"note: {', '.join(rewritten)} of {path} named {MOVED[0]}, the sweep's module path before "
                  f"{MOVED[1]}: rewritten under the new path", file=sys.stderr)
        return tune.Tuner.restore(path, trainable, resume_errored=True)
    param_space = {**config, "cwd": os.getcwd(), **{key: tune.grid_search(config[key]) for key in GRID_KEYS}}
    storage, name = path.rsplit("/", 1)
    return tune.Tuner(
        trainable,
        param_space=param_space,
        tune_config=tune.TuneConfig(max_concurrent_trials=args.max_concurrent, trial_name_creator=trial_name,
                                    trial_dirname_creator=trial_name),
        run_config=tune.RunConfig(
            name=name,
            storage_path=storage,
            failure_config=tune.FailureConfig(max_failures=args.max_failures),
            checkpoint_config=tune.CheckpointConfig(num_to_keep=1),
            callbacks=[SweepProgress(), *callbacks],
            verbose=0,  # Tune's tables: SweepProgress shows the progress instead
        ),
    )


def finished(results: Any) -> list[Any]:
    """The results of the trials that finished (not errored, not interrupted)."""
    return [r for r in results if r.error is None and r.metrics.get("done")]


def sweep(argv: Sequence[str], callbacks: Sequence[Any] = ()) -> Any:
    """Run (or with ``--resume`` continue) the sweep of ``argv``, print and write its summary, and
    return Tune's ``ResultGrid``. ``callbacks``: more ``ray.tune.Callback``s for a new sweep's
    ``RunConfig`` (a resumed one keeps its own). Bad input stops with one ``error:`` line before Ray starts."""
    args, zoo_args = build_parser().parse_known_args(argv)
    tune = _import_tune()
    path = experiment_path(args)
    try:
        if args.resume:
            config = None
            if not tune.Tuner.can_restore(path):
                raise ValueError(f"no sweep to resume at {path} (check -f, --storage-path and --name)")
        else:
            config = make_config(args.algos, args.envs, args.seeds, args.folder, _zoo_args(args, zoo_args),
                                 args.checkpoint_freq)
            check_trials(config)
            if tune.Tuner.can_restore(path):
                raise ValueError(f"a sweep named {args.name!r} is already at {path}: add --resume to continue it, "
                                 "or give another --name")
        check_address(args.address)
    except (ValueError, FileNotFoundError) as error:
        raise SystemExit(f"error: {error}") from None

    import ray

    if not ray.is_initialized():
        try:
            ray.init(address=args.address)
        except (ConnectionError, RuntimeError) as error:
            raise SystemExit(f"error: cannot join the Ray cluster at --address {args.address}: {error}") from None
    results = _tuner(tune, args, config, path, callbacks).fit()

    done = finished(results)
    rows = summarize([(r.config["algo"], r.config["env"], run_dir(r.config)) for r in done])
    csv_path = os.path.join(args.folder, f"{args.name}_summary.csv")
    write_csv(rows, csv_path)
    print(f"\n{format_table(rows)}\n(written to {csv_path}; Tune's experiment: {path})")
    if len(done) < len(results):
        print(f"{len(results) - len(done)} of {len(results)} trials did not finish: "
              "the same command with --resume continues them from their checkpoints")
    return results


def main(argv: Optional[Sequence[str]] = None) -> None:
    """The command: :func:`sweep` of ``argv`` (default ``sys.argv[1:]``); exit status 1 unless every trial finished."""
    results = sweep(sys.argv[1:] if argv is None else argv)
    if len(finished(results)) < len(results):
        raise SystemExit(1)
