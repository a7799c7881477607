"""Sweeps saved before the experiment layer moved into ``sb3_hrl2e.zoo``, continued with ``--resume``.

Tune pickles two of a sweep's objects by their module path: the trials' name function
(:func:`~sb3_hrl2e.zoo.sweep.grid.trial_name`) and the progress callback
(:class:`~sb3_hrl2e.zoo.sweep.progress.SweepProgress`). They are in three of its files:

- ``tuner.pkl`` (a pickle: both);
- ``basic-variant-state-*.json`` (the search algorithm's state, a pickle despite its name: the function);
- ``experiment_state-*.json`` (JSON; each trial is a JSON document inside it, whose functions are
  pickles, hex-encoded under ``CLOUDPICKLE_FALLBACK``: the function, as the trials' name and folder name).

Sweeps saved before the move name them under ``sb3_hrl2e.sweep``, which no longer exists.
:func:`upgrade` rewrites those files with the one mapping :data:`MOVED` before Tune reads them.
Reading them unpickles what they hold, as Tune's own ``--resume`` does: only for sweeps you ran.
Nothing else a sweep saves names a module that moved: its checkpoints' agent ``.zip`` files name the
algorithms' policies, and the trials' configs and results are plain data.
"""

from __future__ import annotations

import fnmatch
import io
import json
import pickle
from typing import Any, Optional

#: the module path that earlier sweeps' Tune files name, and where that code is now
MOVED = ("sb3_hrl2e.sweep", "sb3_hrl2e.zoo.sweep")
PICKLES = ("tuner.pkl", "basic-variant-state-*.json")
EXPERIMENT_STATE = "experiment_state-*.json"
TUNE_FILES = (*PICKLES, EXPERIMENT_STATE)
#: Tune's mark of a pickle inside its JSON (``ray.tune.utils.serialization``)
FALLBACK = "CLOUDPICKLE_FALLBACK"
EARLIER = MOVED[0].encode() + b"."


def current_module(module: str) -> str:
    """``module`` under today's path: a module of :data:`MOVED`'s earlier path moved, any other unchanged."""
    earlier, now = MOVED
    if module == earlier or module.startswith(earlier + "."):
        return now + module[len(earlier):]
    return module


class MovedUnpickler(pickle.Unpickler):
    """An unpickler that finds the classes and functions of earlier module paths where they are now."""

    def find_class(self, module: str, name: str) -> Any:
        return super().find_class(current_module(module), name)


def upgrade_pickle(data: bytes) -> bytes:
    """A pickle, pickled again (with Ray's cloudpickle, as Tune does) under today's module paths."""
    from ray import cloudpickle

    return cloudpickle.dumps(MovedUnpickler(io.BytesIO(data)).load())


def upgrade_json(value: Any) -> Any:
    """A value of Tune's JSON with each pickle under :data:`FALLBACK` that names the earlier path
    upgraded, inside JSON documents held as strings too (each trial's state)."""
    if isinstance(value, dict):
        if value.get("_type") == FALLBACK and isinstance(value.get("value"), str):
            data = bytes.fromhex(value["value"])
            return {**value, "value": upgrade_pickle(data).hex()} if EARLIER in data else value
        return {key: upgrade_json(item) for key, item in value.items()}
    if isinstance(value, list):
        return [upgrade_json(item) for item in value]
    if isinstance(value, str) and value.lstrip().startswith("{") and EARLIER.hex() in value:
        return json.dumps(upgrade_json(json.loads(value)), indent=2)
    return value


def upgraded(name: str, data: bytes) -> Optional[bytes]:
    """The file ``name`` of :data:`TUNE_FILES` under today's module paths, or ``None`` when it names
    no earlier one."""
    if fnmatch.fnmatch(name, EXPERIMENT_STATE):
        return json.dumps(upgrade_json(json.loads(data))).encode() if EARLIER.hex().encode() in data else None
    return upgrade_pickle(data) if EARLIER in data else None


def upgrade(experiment: str) -> list[str]:
    """Rewrite the files of the Tune experiment at ``experiment`` (a folder or a URI, as Tune takes
    it) that name the earlier module path (:func:`upgraded`); the others are left as they are. Each
    file is written beside its old version, then moved over it. Returns the names rewritten."""
    import pyarrow.fs

    filesystem, folder = pyarrow.fs.FileSystem.from_uri(experiment)
    rewritten = []
    for info in filesystem.get_file_info(pyarrow.fs.FileSelector(folder)):
        if info.type != pyarrow.fs.FileType.File or not any(fnmatch.fnmatch(info.base_name, p) for p in TUNE_FILES):
            continue
        with filesystem.open_input_stream(info.path) as f:
            new = upgraded(info.base_name, f.readall())
        if new is None:
            continue
        temporary = f"{info.path}.upgrading"
        with filesystem.open_output_stream(temporary) as f:
            f.write(new)
        filesystem.move(temporary, info.path)
        rewritten.append(info.base_name)
    return sorted(rewritten)
