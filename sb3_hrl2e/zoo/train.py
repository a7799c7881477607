"""sb3-hrl2e train: rl-baselines3-zoo's train with our algorithms (HRL2E, HIRO, HAC) and configs.

    sb3-hrl2e train --algo hrl2e --env hrl2e/AntMaze-v0 -n 10000 --eval-freq 5000 --eval-episodes 2 --progress
    python -m sb3_hrl2e.zoo.train --algo hiro --env AntPush --seed 0 --eval-freq 10000 --eval-episodes 20

Every option of the zoo's train works (listed below: -i to continue a run, -params key:value
overrides, --tensorboard-log, --save-freq, -optimize, ...). What this launcher adds:

- --algo: hrl2e (HRL2E, the default), hiro (HIRO) or hac (HAC);
- --env (default hrl2e/AntMaze-v0): a short name (AntMaze, AntPush, AntMaze-v0), a full id, or a
  gymnasium-robotics id (AntMaze_UMaze-v5, PointMaze_UMaze-v3); runs go to
  logs/<algo>/<env id with / replaced by ->_<run>/, e.g. logs/hrl2e/hrl2e-AntMaze-v0_1/;
- --conf-file defaults to zoo_configs/<algo>.yml, and --gym-packages always includes envs;
- every key and value of the config entry and of -params is checked before a run folder is made;
  an env id with no entry of its own gets the file's default entry, and a note line says so;
- evaluation logs (evaluations.npz, read by sb3-hrl2e plot, and best_model.zip) are written every
  --eval-freq steps, with --eval-episodes episodes each;
- --eval-protocol (hrl2e, the default, or hiro; see sb3_hrl2e.common.evaluation) sets the
  periodic evaluation's env up on our tasks (horizon; whether success ends the episode), under any
  --eval-env-kwargs given; on the paper's tasks (hrl2e/AntMazeHRL2E-v0, hrl2e/AntPush-v0) and on
  hrl2e/AntFall-v0, which the authors' code also runs, evaluation defaults to the HRL2E paper's 20
  episodes every 1e4 steps (hrl2e/AntCorridor-v0: 10), and HRL2E and HIRO are also scored under
  authors-replan (evaluations_authors-replan.npz);
- no evaluation runs before learning_starts; each records the closest distance to the target;
- with --save-replay-buffer, every --save-freq checkpoint also writes the replay buffers to
  replay_buffer.npz (pickle-free) in the run folder, so -i <run>/rl_model_<n>_steps.zip continues a run that
  was killed with its buffers (the zoo alone saves them only at the end); each checkpoint overwrites
  that file, so -i refuses an older checkpoint whose buffers are gone, naming the one that matches;
- -i <zip> continues the agent's step count (the zoo restarts it at 0, which would replay the
  random warm-up): -n is the number of steps added;
- --resume makes the same command continue a run wherever it stopped: -n is then the run's total
  step count, and the run of --seed (with the same -params and --env-kwargs) under -f continues from
  its latest agent whose replay buffers were saved with it (run with --save-replay-buffer), or starts
  when there is none; a run that has reached -n trains nothing more.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable, Optional, Sequence

DEFAULT_ENV = "hrl2e/AntMaze-v0"
# HRL2E paper Sec. V-A: "we evaluate methods every 1e4 steps, and in each evaluation ... twenty times"
PAPER_TASKS = ("hrl2e/AntMazeHRL2E-v0", "hrl2e/AntPush-v0")
# The tasks run with the authors' protocol: the paper's, and AntFall, which their code also builds and
# evaluates the same way (qin-you/HRL2E 8bc8424: train_param_hiro.csv row 2, evaluation_interval 1e4;
# hiro.py evaluate(), 4 x 5 episodes).
AUTHORS_TASKS = PAPER_TASKS + ("hrl2e/AntFall-v0",)
PAPER_EVALUATION = {"--eval-freq": "10000", "--eval-episodes": "20"}
# hrl2e/AntCorridor-v0, the diagnostic task: 10 episodes every 1e4 steps
TASK_EVALUATION = {**{task: PAPER_EVALUATION for task in AUTHORS_TASKS},
                   "hrl2e/AntCorridor-v0": {"--eval-freq": "10000", "--eval-episodes": "10"}}
ZOO_PROTOCOLS = ("hrl2e", "hiro")
# On the authors' tasks HRL2E and HIRO are also scored by the authors' evaluate(), which produced Fig. 3.
AUTHORS_PROTOCOL = "authors-replan"
REPLANNING_ALGOS = ("hrl2e", "hiro")


def _pre_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--algo", default="hrl2e")
    parser.add_argument("--env", default=DEFAULT_ENV)
    parser.add_argument("-conf", "--conf-file", default=None)
    parser.add_argument("--gym-packages", nargs="+", default=[])
    parser.add_argument("-params", "--hyperparams", nargs="+", default=None)
    parser.add_argument("--eval-protocol", default="hrl2e")
    parser.add_argument("--eval-env-kwargs", nargs="+", default=[])
    parser.add_argument("-i", "--trained-agent", default="")
    return parser


def _without(argv: Sequence[str], flags: Sequence[str]) -> list[str]:
    """``argv`` without the options ``flags`` and their values (``-n 10`` or ``-n=10``)."""
    out, skip = [], False
    for arg in argv:
        if skip:
            skip = False
        elif arg in flags:
            skip = True
        elif not any(arg.startswith(flag + "=") for flag in flags):
            out.append(arg)
    return out


def resumed_argv(argv: Sequence[str]) -> Optional[list[str]]:
    """``argv`` (with ``--resume``) as the arguments that continue its run: ``-i`` the latest agent
    saved with its buffers (:func:`sb3_hrl2e.zoo.runs.resume_point`) and ``-n`` the steps left to
    the total ``-n``; ``argv`` without ``--resume`` when the run has not started; None when it has
    reached ``-n`` (a line on stderr says which it is). Its run is the one of ``--seed`` under ``-f``
    trained with the same ``-params`` and ``--env-kwargs``: a run folder of that seed with other ones
    is another experiment, told on stderr and not continued.

    :raises ValueError: ``--resume`` without ``-n`` or ``--seed`` (a run is found by its seed and
        continued to its total), without ``--save-replay-buffer`` (each call would start the run
        again), or with ``-i``
    """
    import envs
    from sb3_hrl2e.zoo import register
    from sb3_hrl2e.zoo.runs import resume_point

    parser = argparse.ArgumentParser(add_help=False, parents=[_pre_parser()])
    parser.add_argument("-f", "--log-folder", default="logs")
    parser.add_argument("--seed", type=int, default=-1)
    parser.add_argument("-n", "--n-timesteps", type=int, default=-1)
    parser.add_argument("--env-kwargs", nargs="+", default=[])
    known, _ = parser.parse_known_args(list(argv))
    if known.n_timesteps <= 0 or known.seed < 0:
        raise ValueError("--resume continues the run of --seed under -f to a total of -n steps: give both "
                         f"(got --seed {known.seed}, -n {known.n_timesteps}), e.g. --seed 0 -n 450000 --resume")
    if "--save-replay-buffer" not in argv:
        raise ValueError("--resume continues from agents saved with their replay buffers: add --save-replay-buffer "
                         "(and --save-freq N for checkpoints during the run), or each call starts the run again")
    if known.trained_agent:
        raise ValueError(f"--resume finds the agent to continue itself: drop -i {known.trained_agent}, or drop --resume "
                         "to continue that agent for -n more steps")
    rest = [arg for arg in argv if arg != "--resume"]
    options = {"hyperparams": register.parse_params(known.hyperparams or []), "env_kwargs": register.parse_params(known.env_kwargs)}
    point = resume_point(known.log_folder, known.algo, envs.resolve_env_id(known.env), known.seed, options)
    where = f"{known.algo} on {known.env}, seed {known.seed}, under {known.log_folder}"
    if point is None:
        print(f"--resume: no agent of {where} saved with its replay buffers: starting the run", file=sys.stderr)
        return rest
    agent, step = point
    if step >= known.n_timesteps:
        print(f"--resume: {agent} has {step} steps, -n is {known.n_timesteps}: the run is complete, nothing to train",
              file=sys.stderr)
        return None
    print(f"--resume: continuing {agent} (step {step}) for {known.n_timesteps - step} steps to {known.n_timesteps}",
          file=sys.stderr)
    return [*_without(rest, ("-n", "--n-timesteps")), "-n", str(known.n_timesteps - step), "-i", str(agent)]


def evaluation_argv(env_id: str, protocol: str, eval_env_kwargs: Sequence[str], rest: Sequence[str]) -> list[str]:
    """The zoo's evaluation options for ``protocol`` on ``env_id``: the protocol's env kwargs before
    the user's ``--eval-env-kwargs`` (the last value of a key wins), and the task's frequency and
    episode count (:data:`TASK_EVALUATION`: the paper's on :data:`AUTHORS_TASKS`) unless given."""
    from sb3_hrl2e.common.evaluation import protocol_env_kwargs

    if protocol not in ZOO_PROTOCOLS:
        raise ValueError(
            f"--eval-protocol {protocol!r}: the zoo's periodic evaluation takes one of {ZOO_PROTOCOLS} "
            "('authors-replan' works with `sb3-hrl2e evaluate --protocol authors-replan` on a saved model)"
        )
    items = [f"{key}:{value}" for key, value in protocol_env_kwargs(env_id, protocol).items()] + list(eval_env_kwargs)
    out = ["--eval-env-kwargs", *items] if items else []
    if env_id in TASK_EVALUATION:
        for flag, value in TASK_EVALUATION[env_id].items():
            if not any(arg == flag or arg.startswith(flag + "=") for arg in rest):
                out += [flag, value]
    return out


def eval_protocols(algo: str, env_id: str, primary: str) -> tuple[str, ...]:
    """The protocols of the periodic evaluation, ``primary`` first: on :data:`AUTHORS_TASKS` HRL2E
    and HIRO are also scored under ``authors-replan`` (the authors' ``evaluate()``)."""
    if env_id in AUTHORS_TASKS and algo in REPLANNING_ALGOS and primary != AUTHORS_PROTOCOL:
        return (primary, AUTHORS_PROTOCOL)
    return (primary,)


def zoo_argv(argv: Sequence[str]) -> list[str]:
    """The zoo's ``train`` arguments for our launcher's ``argv``; raises ``ValueError`` for an
    unknown algorithm, environment or hyperparameter key, a bad hyperparameter value (naming
    the accepted ones), or a ``-i`` file that is not an agent ``.zip``, was saved by another
    algorithm than ``--algo`` or whose replay buffers were overwritten by a later checkpoint,
    before the zoo creates a run folder
    (``FileNotFoundError`` for a ``-i`` file that does not exist)."""
    import envs
    from sb3_hrl2e.zoo import register
    from sb3_hrl2e.common.resume import check_trained_agent

    known, rest = _pre_parser().parse_known_args(list(argv))
    register.check_algo(known.algo)
    env_id = envs.resolve_env_id(known.env)
    conf = known.conf_file or str(register.config_path(known.algo))
    params = register.parse_params(known.hyperparams or [])
    register.check_hyperparams(known.algo, params, where="-params")
    if conf.endswith((".yml", ".yaml")):
        _check_entry(known.algo, env_id, conf, params, known.hyperparams)
    if known.trained_agent:
        check_trained_agent(known.trained_agent)
        _check_agent_algorithm(known.trained_agent, known.algo)
    out = [*rest, "--algo", known.algo, "--env", env_id, "--conf-file", conf]
    out += ["--trained-agent", known.trained_agent] if known.trained_agent else []
    out += ["--gym-packages", "envs", *[p for p in known.gym_packages if p != "envs"]]
    out += evaluation_argv(env_id, known.eval_protocol, known.eval_env_kwargs, rest)
    if known.hyperparams:
        out += ["-params", *known.hyperparams]
    return out


def _check_agent_algorithm(agent: str, algo: str) -> None:
    """Refuse ``-i agent`` saved by another algorithm than ``--algo algo``, naming the ``--algo``
    that continues it (read from the zip's JSON data, nothing unpickled).

    :raises ValueError: naming the agent's algorithm and the flag to pass
    """
    from sb3_hrl2e.common.safe_load import read_agent_data
    from sb3_hrl2e.zoo.register import ALGORITHMS, algo_named

    saved_by, expected = read_agent_data(agent).get("algorithm_name"), ALGORITHMS[algo].__name__
    if saved_by == expected:
        return
    flag = algo_named(saved_by)
    hint = f"pass --algo {flag} to continue it" if flag else f"-i continues agents saved by one of {sorted(ALGORITHMS)}"
    saver = saved_by or "another library (it records no sb3-hrl2e algorithm)"
    raise ValueError(f"-i {agent}: an agent saved by {saver}, but --algo {algo} trains {expected}: {hint}")


def _check_entry(algo: str, env_id: str, conf: str, params: dict, params_text: Optional[list[str]]) -> None:
    """Check the keys of every entry of the YAML file ``conf`` and the values of the entry the zoo
    will use for ``env_id`` (its own or ``default``) with ``-params`` on top. Falling to ``default``
    is said in one line on stderr, naming the file and the entry: its settings were not chosen for
    the task (``default`` is gymnasium-robotics' mazes')."""
    from sb3_hrl2e.zoo import register

    config = register.check_config_file(algo, conf)
    entry = register.entry_for(config, env_id)
    if env_id not in config:
        print(f"note: {conf} has no entry for {env_id}: using its 'default' entry", file=sys.stderr)
    where = f"{conf} [{env_id if env_id in config else 'default'}]"
    if params_text:
        where += f" with -params {' '.join(params_text)}"
    register.check_values(algo, {**entry, **params}, where=where)


def main(argv: Optional[Sequence[str]] = None, experiment_manager: Optional[Callable[..., Any]] = None) -> None:
    """Register our algorithms and run ``rl_zoo3.train.train()`` on the rewritten arguments, with
    ``experiment_manager`` (default :class:`~sb3_hrl2e.common.resume.ContinuingExperimentManager`
    with the periodic evaluation's protocols, called with the zoo's ``ExperimentManager``
    arguments) in place of the zoo's ``ExperimentManager``."""
    import functools

    import envs
    from sb3_hrl2e.zoo import register
    from sb3_hrl2e.common.resume import ContinuingExperimentManager

    argv = list(sys.argv[1:] if argv is None else argv)
    if "--resume" in argv and not ("-h" in argv or "--help" in argv):
        try:
            argv = resumed_argv(argv)
        except ValueError as error:
            raise SystemExit(f"error: {error}") from None
        if argv is None:
            return
    known, _ = _pre_parser().parse_known_args(argv)
    if "-h" in argv or "--help" in argv:
        print(__doc__)
        new_argv, manager = argv, ContinuingExperimentManager
    else:
        try:
            new_argv = zoo_argv(argv)
            manager = functools.partial(
                ContinuingExperimentManager,
                eval_protocols=eval_protocols(known.algo, envs.resolve_env_id(known.env), known.eval_protocol),
                eval_env_overrides=register.parse_params(known.eval_env_kwargs),
            )
        except (ValueError, FileNotFoundError) as error:
            raise SystemExit(f"error: {error}") from None
    register.register_algorithms()
    import rl_zoo3.train

    zoo_manager = rl_zoo3.train.ExperimentManager
    rl_zoo3.train.ExperimentManager = experiment_manager or manager
    try:
        with register.zoo_argv("sb3-hrl2e train", new_argv):
            rl_zoo3.train.train()
    finally:
        rl_zoo3.train.ExperimentManager = zoo_manager


if __name__ == "__main__":
    main()
