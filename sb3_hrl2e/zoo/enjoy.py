"""rl-baselines3-zoo's ``enjoy`` (or, with ``--record``, ``record_video``) for HRL2E and HIRO.

    python -m sb3_hrl2e.zoo.enjoy --algo hrl2e --env hrl2e/AntMaze-v0 -f logs --exp-id 0 --load-best
    MUJOCO_GL=egl python -m sb3_hrl2e.zoo.enjoy --record --algo hrl2e --env AntMaze -f logs -n 1000

Every option of ``python -m rl_zoo3.enjoy`` / ``rl_zoo3.record_video`` works; ``--algo`` defaults
to ``hrl2e`` and is checked, ``--env`` accepts short names, ``-f`` defaults to ``logs`` and
``--gym-packages envs`` is added (``record_video`` has no such option: ``envs`` is imported here).
The agent is loaded with ``safe=True`` (nothing unpickled from it, as in ``sb3-hrl2e evaluate``);
``--no-safe`` loads it as the zoo does, for files you trust that safe loading refuses.
For videos with the target and subgoal drawn, see ``sb3-hrl2e video``.
"""

from __future__ import annotations

import argparse
import runpy
import sys
from typing import Optional, Sequence


def zoo_argv(argv: Sequence[str], record: bool = False) -> tuple[list[str], bool]:
    """The zoo's ``enjoy``/``record_video`` arguments for ``argv`` (``ValueError`` for a bad algo/env),
    and whether to load the agent safely (``--safe``, the default, or ``--no-safe``)."""
    import envs
    from sb3_hrl2e.zoo import register

    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--algo", default="hrl2e")
    parser.add_argument("--env", default="hrl2e/AntMaze-v0")
    parser.add_argument("-f", "--folder", default="logs")
    parser.add_argument("--gym-packages", nargs="+", default=[])
    parser.add_argument("--safe", action=argparse.BooleanOptionalAction, default=True)
    known, rest = parser.parse_known_args(list(argv))
    register.check_algo(known.algo)
    out = [*rest, "--algo", known.algo, "--env", envs.resolve_env_id(known.env), "-f", known.folder]
    if not record:
        out += ["--gym-packages", "envs", *[p for p in known.gym_packages if p != "envs"]]
    return out, known.safe


def main(argv: Optional[Sequence[str]] = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    record = "--record" in argv
    argv = [a for a in argv if a != "--record"]
    if "-h" in argv or "--help" in argv:
        print(__doc__)
        new_argv, safe = argv, True
    else:
        try:
            new_argv, safe = zoo_argv(argv, record=record)
        except ValueError as error:
            raise SystemExit(f"error: {error}") from None
    import envs  # noqa: F401  (registers our ids for record_video, which has no --gym-packages)
    from sb3_hrl2e.zoo import register

    register.register_algorithms(safe=safe)
    import rl_zoo3.enjoy

    with register.zoo_argv("sb3_hrl2e.zoo.enjoy", new_argv):
        if record:
            # record_video is a script: run it as __main__ (it reads the shared rl_zoo3.ALGOS)
            runpy.run_module("rl_zoo3.record_video", run_name="__main__")
        else:
            rl_zoo3.enjoy.enjoy()


if __name__ == "__main__":
    main()
