"""rl-baselines3-zoo integration: our algorithms, where their YAML configs live, and key checks.

``ALGORITHMS`` is the one registry: the launcher copies it into ``rl_zoo3.ALGOS``, the CLI and
the tests iterate over it. A new algorithm is one line here plus ``zoo_configs/<name>.yml``.

The configs' source of truth is the top-level ``zoo_configs/`` folder of the repository. A checkout
or ``pip install -e .`` reads it in place; a regular install ships it through setup.cfg's
``[options.data_files]`` to ``<prefix>/share/sb3-hrl2e/zoo_configs/`` (see :func:`config_dir`).
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import inspect
import os
import sys
import sysconfig
from pathlib import Path
from typing import Any, Iterator, Optional, Sequence

import yaml

from sb3_hrl2e.hac import HAC
from sb3_hrl2e.hiro import HIRO
from sb3_hrl2e.hrl2e import HRL2E

ALGORITHMS: dict[str, type] = {"hrl2e": HRL2E, "hiro": HIRO, "hac": HAC}

# Keys of a zoo YAML entry that rl_zoo3's ExperimentManager consumes itself (not constructor args).
ZOO_KEYS = frozenset(
    {
        "n_timesteps",
        "n_envs",
        "normalize",
        "normalize_kwargs",
        "env_wrapper",
        "vec_env_wrapper",
        "callback",
        "monitor_kwargs",
        "env_kwargs",
        "frame_stack",
        "noise_type",
        "noise_std",
    }
)

CONFIG_DIR_ENV = "SB3_HRL2E_ZOO_CONFIGS"


class RunFileLoader(yaml.SafeLoader):
    """YAML's safe loader (no Python objects built, no code run) that also reads the one Python tag
    the zoo writes into a run's ``args.yml`` and ``config.yml``: an ``OrderedDict`` given as its
    list of pairs, read as a dict. Any other Python tag is refused (``yaml.constructor.ConstructorError``)."""


def _ordered_dict(loader: yaml.SafeLoader, node: yaml.Node) -> dict[str, Any]:
    (pairs,) = loader.construct_sequence(node, deep=True)
    return dict(pairs)


RunFileLoader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict", _ordered_dict)


def read_run_file(path: str | Path) -> dict[str, Any]:
    """A zoo run's ``args.yml`` or ``config.yml`` as a dict, read with :class:`RunFileLoader`."""
    with open(path) as f:
        return dict(yaml.load(f, Loader=RunFileLoader) or {})


def config_dir() -> Path:
    """The folder of the zoo YAML files.

    In order: ``$SB3_HRL2E_ZOO_CONFIGS``; ``zoo_configs/`` beside the ``sb3_hrl2e`` package (a checkout
    or an editable install); ``share/sb3-hrl2e/zoo_configs`` under the install prefixes (a regular install).
    """
    candidates = []
    if os.environ.get(CONFIG_DIR_ENV):
        candidates.append(Path(os.environ[CONFIG_DIR_ENV]))
    candidates.append(Path(__file__).resolve().parents[2] / "zoo_configs")
    for prefix in {sys.prefix, sys.base_prefix, sysconfig.get_path("data")}:
        candidates.append(Path(prefix) / "share" / "sb3-hrl2e" / "zoo_configs")
    candidates.append(Path.home() / ".local" / "share" / "sb3-hrl2e" / "zoo_configs")
    for candidate in candidates:
        if candidate.is_dir() and any(candidate.glob("*.yml")):
            return candidate
    raise FileNotFoundError(f"zoo_configs/ not found; looked in {[str(c) for c in candidates]}")


def config_files() -> list[Path]:
    """Every YAML file in :func:`config_dir`, sorted by name."""
    return sorted(config_dir().glob("*.yml"))


def check_algo(algo: str) -> type:
    """The class registered as ``algo``; ``ValueError`` naming the accepted ones otherwise."""
    if algo not in ALGORITHMS:
        raise ValueError(f"Unknown algorithm {algo!r}: expected one of {sorted(ALGORITHMS)}")
    return ALGORITHMS[algo]


def algo_named(class_name: Optional[str]) -> Optional[str]:
    """The ``--algo`` of the algorithm class called ``class_name`` (an agent's ``algorithm_name``),
    or None for a name that is none of ours."""
    return next((algo for algo, algorithm in ALGORITHMS.items() if algorithm.__name__ == class_name), None)


def config_path(algo: str) -> Path:
    """``zoo_configs/<algo>.yml``."""
    check_algo(algo)
    path = config_dir() / f"{algo}.yml"
    if not path.is_file():
        raise FileNotFoundError(f"no zoo config for {algo!r}: {path} does not exist")
    return path


def load_config(path: str | Path) -> dict[str, dict[str, Any]]:
    """A zoo YAML file as ``{env_id: hyperparameters}``."""
    with open(path) as f:
        config = yaml.safe_load(f)
    if not isinstance(config, dict) or not all(isinstance(v, dict) for v in config.values()):
        raise ValueError(f"{path}: expected a mapping of env ids to mappings of hyperparameters")
    return config


def accepted_keys(algo_class: type) -> set[str]:
    """Constructor arguments of ``algo_class`` (along its MRO when it forwards ``**kwargs``) and the zoo's keys."""
    names: set[str] = set()
    for cls in algo_class.__mro__:
        if "__init__" not in vars(cls):
            continue
        params = inspect.signature(cls.__init__).parameters
        names |= {n for n, p in params.items() if p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)}
        if not any(p.kind == p.VAR_KEYWORD for p in params.values()):
            break
    names -= {"self", "env", "_init_setup_model", "seed", "tensorboard_log", "verbose", "device"}
    return names | ZOO_KEYS


def check_hyperparams(algo: str, hyperparams: dict[str, Any], where: str = "") -> None:
    """Raise ``ValueError`` naming any key that is neither a constructor argument of ``algo`` nor a
    key the zoo consumes, with the closest accepted key and the full accepted list."""
    accepted = accepted_keys(check_algo(algo))
    for key in hyperparams:
        if key not in accepted:
            close = difflib.get_close_matches(key, accepted, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(
                f"Unknown hyperparameter {key!r}{' in ' + where if where else ''} for {algo}{hint}; "
                f"accepted keys: {sorted(accepted)}"
            )


def check_config_file(algo: str, path: str | Path) -> dict[str, dict[str, Any]]:
    """Load a zoo YAML file and check every entry's keys (see :func:`check_hyperparams`)."""
    config = load_config(path)
    for env_id, hyperparams in config.items():
        check_hyperparams(algo, hyperparams, where=f"{path} [{env_id}]")
    return config


def parse_params(items: Sequence[str]) -> dict[str, Any]:
    """``-params key:value ...`` as the zoo reads them (rl_zoo3's ``StoreDict``: each value is
    evaluated as Python); ``ValueError`` naming the item whose value does not evaluate."""
    from rl_zoo3.utils import StoreDict

    params: dict[str, Any] = {}
    for item in items:
        namespace = argparse.Namespace()
        try:
            StoreDict([], "params")(None, namespace, [item])
        except Exception as error:  # eval of the user's text: any error is a bad value
            raise ValueError(
                f"-params {item!r}: the value after ':' must be a Python expression (strings quoted); "
                f"{type(error).__name__}: {error}"
            ) from None
        params.update(namespace.params)
    return params


def constructor_kwargs(hyperparams: dict[str, Any]) -> dict[str, Any]:
    """The constructor arguments the zoo makes of one entry: its own keys dropped, a learning-rate
    string or number turned into a schedule (its ``_preprocess_schedules``), a ``policy_kwargs``
    string evaluated and a dotted ``policy`` name imported; ``ValueError`` naming the key whose
    value cannot be read."""
    from rl_zoo3.exp_manager import ExperimentManager
    from rl_zoo3.utils import get_class_by_name

    conversions = {
        "learning_rate": lambda value: ExperimentManager._preprocess_schedules({"learning_rate": value})["learning_rate"],
        "policy_kwargs": lambda value: eval(value) if isinstance(value, str) else value,
        "policy": lambda value: get_class_by_name(value) if isinstance(value, str) and "." in value else value,
    }
    kwargs = {k: v for k, v in hyperparams.items() if k not in ZOO_KEYS}
    for key, convert in conversions.items():
        if key in kwargs:
            try:
                kwargs[key] = convert(kwargs[key])
            except Exception as error:  # eval / import of the user's text: any error is a bad value
                raise ValueError(f"{key}: cannot read {kwargs[key]!r} ({type(error).__name__}: {error})") from None
    return kwargs


def check_values(algo: str, hyperparams: dict[str, Any], where: str = "") -> None:
    """Raise ``ValueError`` for a bad hyperparameter value: the constructor's own checks run on
    what the zoo would pass (:func:`constructor_kwargs`), without an env or networks."""
    algo_class = check_algo(algo)
    prefix = f"bad hyperparameter value{' in ' + where if where else ''}: "
    try:
        algo_class(env=None, _init_setup_model=False, **constructor_kwargs(hyperparams))
    except (ValueError, TypeError) as error:
        raise ValueError(prefix + str(error)) from None


class SafeLoading:
    """An algorithm as the zoo's ``enjoy``/``record_video`` see it, whose ``load`` is ``load(..., safe=True)``."""

    def __init__(self, algorithm: type):
        self.algorithm = algorithm

    def load(self, *args: Any, **kwargs: Any) -> Any:
        return self.algorithm.load(*args, safe=True, **kwargs)


def register_algorithms(safe: bool = False) -> None:
    """Add :data:`ALGORITHMS` to ``rl_zoo3.ALGOS``, and point the zoo modules our launchers run
    (``rl_zoo3.utils``, ``train``, ``exp_manager``, ``enjoy``; ``record_video`` reads
    ``rl_zoo3.utils.ALGOS``) at a dict of only ours, so their ``--algo`` choices are ours.
    Also registers their Optuna samplers (:mod:`sb3_hrl2e.zoo.hyperparams_opt`) for the zoo's ``-optimize``.

    :param safe: ``enjoy`` and ``record_video`` load agents with ``safe=True`` (:class:`SafeLoading`)
    """
    import rl_zoo3
    import rl_zoo3.enjoy
    import rl_zoo3.exp_manager
    import rl_zoo3.hyperparams_opt
    import rl_zoo3.train
    import rl_zoo3.utils

    from sb3_hrl2e.zoo.hyperparams_opt import SAMPLERS, convert_params

    rl_zoo3.ALGOS.update(ALGORITHMS)
    rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER.update(SAMPLERS)
    rl_zoo3.hyperparams_opt.HYPERPARAMS_CONVERTER.update(dict.fromkeys(SAMPLERS, convert_params))
    ours = dict(ALGORITHMS)
    for module in (rl_zoo3.utils, rl_zoo3.train, rl_zoo3.exp_manager, rl_zoo3.enjoy):
        module.ALGOS = ours
    if safe:
        loading = {name: SafeLoading(algorithm) for name, algorithm in ALGORITHMS.items()}
        for module in (rl_zoo3.utils, rl_zoo3.enjoy):
            module.ALGOS = loading


def entry_for(config: dict[str, dict[str, Any]], env_id: str) -> dict[str, Any]:
    """The zoo's lookup: the entry keyed by ``env_id``, else ``default``."""
    if env_id in config:
        return dict(config[env_id])
    if "default" in config:
        return dict(config["default"])
    raise ValueError(f"no entry for {env_id!r} and no 'default' entry; entries: {sorted(config)}")


def build_model(algo: str, env_id: str, hyperparams: dict[str, Any], **overrides: Any) -> Any:
    """Build a model from one YAML entry the way the zoo does (zoo keys consumed, ``policy_kwargs``
    strings eval'd, ``env_wrapper`` applied), with ``overrides`` on top (e.g. tiny nets in tests)."""
    import gymnasium
    from rl_zoo3.utils import get_wrapper_class

    import envs

    algo_class = check_algo(algo)
    hyperparams = {**hyperparams, **overrides}
    check_hyperparams(algo, hyperparams)
    wrapper = get_wrapper_class(hyperparams)
    env_kwargs = hyperparams.get("env_kwargs") or {}
    kwargs = constructor_kwargs(hyperparams)
    env = gymnasium.make(envs.resolve_env_id(env_id), **env_kwargs)
    if wrapper is not None:
        env = wrapper(env)
    return algo_class(env=env, **kwargs)


__all__ = [
    "ALGORITHMS",
    "ZOO_KEYS",
    "accepted_keys",
    "build_model",
    "check_algo",
    "check_config_file",
    "check_hyperparams",
    "check_values",
    "config_dir",
    "config_files",
    "config_path",
    "constructor_kwargs",
    "entry_for",
    "load_config",
    "parse_params",
    "register_algorithms",
]


@contextlib.contextmanager
def zoo_argv(prog: str, argv: Sequence[str]) -> Iterator[None]:
    """Run a zoo entry point (which parses ``sys.argv``) on ``[prog, *argv]``, restoring ``sys.argv`` after."""
    old_argv = sys.argv
    sys.argv = [prog, *argv]
    try:
        yield
    finally:
        sys.argv = old_argv
