"""Loading an agent ``.zip`` without unpickling anything from it (``load(path, safe=True)``).

SB3's ``data`` entry is JSON; values JSON cannot hold (the policy class, the spaces, the schedules,
runtime buffers) are stored cloudpickled under ``":serialized:"``, next to a readable description
of each (for a ``Box``: ``dtype``, ``_shape``, ``low``, ``high`` as numpy prints them). SB3's
``load(..., custom_objects=...)`` never unpickles a key it is given a replacement for, so
:func:`readable_objects` builds a replacement for *every* pickled key of the file from readable
fields and the algorithm itself, or raises :class:`UnsafeFieldError` naming the field it cannot
rebuild. The weights are read by SB3 with ``torch.load(..., weights_only=True)``, which runs no code.

What is rebuilt, key by key:

- ``policy_class``: the algorithm's own ``MlpPolicy`` (the file's readable ``__module__`` must be
  that class's module: a custom policy class is refused);
- ``observation_space`` / ``action_space``: a ``Box`` from ``dtype``, ``_shape``, ``low`` and
  ``high`` (numpy's printed values, which hold every float32 bound our tasks use exactly; a
  summarised array, printed with ``...``, is refused); other space types are refused (our agents'
  spaces are always ``Box``: the goal-conditioned wrapper flattens gymnasium-robotics' ``Dict``
  observations);
- ``learning_rate``: a number is stored readable; a ``ConstantSchedule`` (what rl-baselines3-zoo
  turns every number of a config into) is rebuilt as its readable ``val``; any other schedule
  given as a function is refused;
- ``lr_schedule`` and ``_member_counts``: nothing (``_setup_model``, which SB3's ``load`` calls
  next, builds them again from ``learning_rate`` and ``n_low_level_policies``);
- ``train_freq``: one update per step, as our algorithms always train;
- ``goal_bound``: files saved before safe loading existed pickled this list of numpy floats; it
  is rebuilt from ``env`` when one is given, else refused;
- runtime state that no readable field describes: ``_last_obs``, ``_last_episode_starts``,
  ``ep_info_buffer``, ``ep_success_buffer`` (``None``: the next ``learn`` starts a new episode and
  new statistics windows).

Any other pickled key (a custom ``action_noise``, ``policy_kwargs`` holding a class such as
``activation_fn``, ...) is refused with its name.
"""

from __future__ import annotations

import json
import re
import zipfile
from typing import Any, Optional

import gymnasium as gym
import numpy as np
from stable_baselines3.common.type_aliases import TrainFreq, TrainFrequencyUnit

from sb3_hrl2e.common.wrappers import goal_spec

SERIALIZED = ":serialized:"
CONSTANT_SCHEDULE = "<class 'stable_baselines3.common.utils.ConstantSchedule'>"
#: restored as "nothing yet": the next ``learn`` starts the runtime state afresh, and ``_setup_model``
#: (called by SB3's ``load`` right after) rebuilds the schedule and the members' counts
NOT_RESTORED = ("_last_obs", "_last_episode_starts", "ep_info_buffer", "ep_success_buffer", "lr_schedule", "_member_counts")


class UnsafeFieldError(ValueError):
    """A field of an agent file that only unpickling could restore."""

    def __init__(self, path: Any, field: str, why: str):
        self.field = field
        super().__init__(
            f"{path}: field {field!r} cannot be loaded safely ({why}); load it with safe=False "
            "(CLI: --no-safe) only if you trust the file's author"
        )


def read_agent_data(path: Any) -> dict[str, Any]:
    """The JSON ``data`` entry of an agent ``.zip`` (a path or an open binary file, which is left
    where it was), as stored: pickled values stay text.

    :raises ValueError: not a zip, or no readable ``data`` entry in it
    """
    start = path.tell() if hasattr(path, "tell") else None
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError, EOFError) as error:
        raise ValueError(f"{path} is not a readable agent .zip (truncated, corrupt, or not saved by SB3): {error}") from None
    if start is not None:
        path.seek(start)
    return data


def saved_step(path: Any) -> int:
    """The step count (``num_timesteps``) an agent ``.zip`` was saved at, read without unpickling.

    :raises ValueError: not a readable agent ``.zip``, or one without a step count
    """
    step = read_agent_data(path).get("num_timesteps")
    if not isinstance(step, int):
        raise ValueError(f"{path} records no step count (num_timesteps: {step!r}): not an agent saved by SB3")
    return step


def _array(path: Any, field: str, text: Any, dtype: np.dtype, shape: tuple[int, ...]) -> np.ndarray:
    """An array printed by numpy (``'[-1. -1.]'``, ``'[-inf  inf]'``) read back without ``eval``."""
    if not isinstance(text, str) or "..." in text:
        raise UnsafeFieldError(path, field, f"its bounds are not printed in full: {text!r}")
    try:
        values = np.array(text.replace("[", " ").replace("]", " ").split(), dtype=np.float64)
    except ValueError:
        raise UnsafeFieldError(path, field, f"unreadable bounds {text!r}") from None
    if values.size == 1 and int(np.prod(shape)) != 1:
        values = np.full(shape, values[0])
    if values.size != int(np.prod(shape)):
        raise UnsafeFieldError(path, field, f"bounds {text!r} do not have shape {shape}")
    return values.reshape(shape).astype(dtype)


def _box(path: Any, field: str, stored: dict[str, Any]) -> gym.spaces.Box:
    """A ``Box`` from the readable fields SB3 stores beside a pickled one."""
    kind = stored.get(":type:", "")
    if kind != "<class 'gymnasium.spaces.box.Box'>":
        raise UnsafeFieldError(path, field, f"a space of type {kind}; safe loading rebuilds gymnasium Box spaces only")
    try:
        dtype = np.dtype(stored["dtype"])
        shape = tuple(int(n) for n in stored["_shape"])
    except (KeyError, TypeError) as error:
        raise UnsafeFieldError(path, field, f"no readable dtype and shape ({error})") from None
    low = _array(path, field, stored.get("low"), dtype, shape)
    high = _array(path, field, stored.get("high"), dtype, shape)
    return gym.spaces.Box(low, high, shape, dtype)


def _learning_rate(stored: Any) -> Optional[float]:
    """The constant learning rate a ``data`` value stands for: a number, or a pickled
    ``ConstantSchedule`` with its readable ``val``; ``None`` for anything else."""
    if isinstance(stored, dict) and stored.get(":type:") == CONSTANT_SCHEDULE:
        stored = stored.get("val")
    if isinstance(stored, (int, float)) and not isinstance(stored, bool):
        return float(stored)
    return None


def _goal_bound(path: Any, env: Any) -> list[float]:
    """``goal_bound`` of an older file, from the env the agent is loaded with."""
    if env is None:
        raise UnsafeFieldError(path, "goal_bound", "files saved before safe loading pickled it; pass env=... to rebuild it from the task")
    return goal_spec(env)[2]


def readable_objects(path: Any, algorithm: type, env: Any = None, custom_objects: Optional[dict[str, Any]] = None) -> dict[str, Any]:
    """``custom_objects`` for SB3's ``load`` that replace every pickled value of the agent file at
    ``path`` (the caller's own ``custom_objects`` take precedence), so that nothing is unpickled.

    :param algorithm: the class loading the file (its ``MlpPolicy`` is the policy class)
    :param env: the VecEnv the agent is loaded with, or ``None``
    :raises UnsafeFieldError: a pickled field that readable fields cannot rebuild
    """
    data = read_agent_data(path)
    given = dict(custom_objects or {})
    rebuilt: dict[str, Any] = {}
    for field, stored in data.items():
        if field in given or not (isinstance(stored, dict) and SERIALIZED in stored):
            continue
        if field == "policy_class":
            policy = algorithm.policy_aliases["MlpPolicy"]
            if stored.get("__module__") != policy.__module__:
                raise UnsafeFieldError(path, field, f"a policy from {stored.get('__module__')!r}, not {algorithm.__name__}'s {policy.__name__}")
            rebuilt[field] = policy
        elif field in ("observation_space", "action_space"):
            rebuilt[field] = _box(path, field, stored)
        elif field == "learning_rate":
            rate = _learning_rate(stored)
            if rate is None:
                raise UnsafeFieldError(path, field, "a schedule given as a function")
            rebuilt[field] = rate
        elif field == "train_freq":
            rebuilt[field] = TrainFreq(1, TrainFrequencyUnit.STEP)
        elif field == "goal_bound":
            rebuilt[field] = _goal_bound(path, env)
        elif field in NOT_RESTORED:
            rebuilt[field] = None
        else:
            what = re.sub(r"^<class '(.*)'>$", r"\1", str(stored.get(":type:", "an object")))
            raise UnsafeFieldError(path, field, f"a pickled {what}")
    return {**rebuilt, **given}
