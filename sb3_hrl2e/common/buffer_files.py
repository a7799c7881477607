"""Replay buffers in a pickle-free file: a numpy ``.npz`` of arrays plus a JSON header.

``write_buffers`` stores, for each named buffer, every numpy array attribute as the array
``<name>/<attribute>`` and every plain value (numbers, booleans, strings, ``None``, lists of them)
in the header; attributes of any other type (the torch device, the spaces) are not stored, and
the loading model's own are kept. ``read_buffers`` opens the file with ``allow_pickle=False`` and
fills the loading model's buffers, which must be of the same class and hold the same attributes
with the same shapes and dtypes (the same ``buffer_size``, observation and action sizes, ...).
Header values other than the write position and the fill flag must equal the loading buffer's.
"""

from __future__ import annotations

import json
from typing import Any, BinaryIO

import numpy as np

#: plain values that change as a buffer fills (all others are settings that must match)
FILL_STATE = ("pos", "full")
HEADER = "header.json"


def _plain(value: Any) -> bool:
    """Whether ``value`` goes into the header: a number (numpy's too), boolean, string, ``None`` or a list of them."""
    if value is None or isinstance(value, (bool, int, float, str, np.generic)):
        return True
    return isinstance(value, (list, tuple)) and all(_plain(v) for v in value)


def _as_json(value: Any) -> Any:
    """``value`` as JSON stores it (tuples become lists, numpy scalars Python numbers)."""
    return json.loads(json.dumps(value.item() if isinstance(value, np.generic) else value))


def write_buffers(file: BinaryIO, header: dict[str, Any], buffers: dict[str, Any]) -> None:
    """Write ``buffers`` (name -> buffer object) and ``header`` (plain values) to ``file`` as ``.npz``."""
    arrays: dict[str, np.ndarray] = {}
    layout: dict[str, dict[str, Any]] = {}
    for name, buffer in buffers.items():
        values: dict[str, Any] = {}
        for attribute, value in vars(buffer).items():
            if isinstance(value, np.ndarray):
                arrays[f"{name}/{attribute}"] = value
            elif _plain(value):
                values[attribute] = _as_json(value)
        layout[name] = {"class": type(buffer).__name__, "values": values}
    text = json.dumps({**header, "buffers": layout})
    np.savez(file, **{HEADER: np.array(text)}, **arrays)


def read_header(path: Any) -> dict[str, Any]:
    """The JSON header of a buffer file (no array is read)."""
    with np.load(path, allow_pickle=False) as archive:
        return json.loads(str(archive[HEADER]))


def read_buffers(path: Any, buffers: dict[str, Any]) -> None:
    """Fill ``buffers`` (name -> the loading model's buffer) from the file at ``path``.

    :raises ValueError: a buffer is missing or of another class, an array is missing or has
        another shape or dtype, or a setting differs
    """
    with np.load(path, allow_pickle=False) as archive:
        layout = json.loads(str(archive[HEADER]))["buffers"]
        loaded: dict[str, dict[str, Any]] = {}
        for name, buffer in buffers.items():
            if name not in layout or layout[name]["class"] != type(buffer).__name__:
                found = layout.get(name, {}).get("class", "nothing")
                raise ValueError(f"{path}: buffer {name!r} should be a {type(buffer).__name__}, the file holds {found}")
            updates: dict[str, Any] = {}
            for attribute, value in vars(buffer).items():
                key = f"{name}/{attribute}"
                if isinstance(value, np.ndarray):
                    if key not in archive.files:
                        raise ValueError(f"{path}: no array {key!r}")
                    stored = archive[key]
                    if stored.shape != value.shape or stored.dtype != value.dtype:
                        raise ValueError(
                            f"{path}: {key} has shape {stored.shape} and dtype {stored.dtype}, "
                            f"this model's has {value.shape} and {value.dtype}"
                        )
                    updates[attribute] = stored
                elif _plain(value):
                    saved = layout[name]["values"].get(attribute)
                    if attribute in FILL_STATE:
                        updates[attribute] = saved
                    elif saved != _as_json(value):
                        raise ValueError(f"{path}: {name} buffer saved with {attribute}={saved!r}, this model has {value!r}")
            loaded[name] = updates
    for name, updates in loaded.items():
        vars(buffers[name]).update(updates)
