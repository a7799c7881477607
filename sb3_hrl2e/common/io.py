"""Saving that never destroys the previous file, and checked loading of replay buffers.

A save goes to a temporary file in the target's folder, is flushed to disk, and is renamed over the
target only when complete (``os.replace`` is atomic on POSIX and Windows), so a process killed
mid-save leaves the previous file as it was.

What loading trusts: an agent ``.zip`` (SB3's format) holds the networks and optimizer states as
``.pth`` files, which SB3 reads with ``torch.load(..., weights_only=True)`` (no code runs), and a
JSON ``data`` entry in which some values (the policy class, spaces, schedules) are cloudpickled:
deserialising those runs code from the file. Replay buffers are pickles (as in SB3). So only load
agents and buffers you trust; ``check_agent_zip`` rejects broken files and other algorithms'
agents before anything is unpickled.
"""

from __future__ import annotations

import json
import os
import pathlib
import tempfile
import zipfile
from typing import Any, BinaryIO, Callable, Union

from stable_baselines3.common.save_util import load_from_pkl, save_to_pkl

PathLike = Union[str, os.PathLike]

REPLAY_BUFFER_KEYS = ("n_low_level_policies", "c", "low_level", "high_level", "gates")


def _with_suffix(path: PathLike, suffix: str) -> pathlib.Path:
    """SB3's convention: a path without a suffix gets ``.suffix``."""
    path = pathlib.Path(path)
    return path if path.suffix else path.with_name(f"{path.name}.{suffix}")


def atomic_write(path: Union[PathLike, BinaryIO], suffix: str, write: Callable[[BinaryIO], None]) -> None:
    """Call ``write(file)`` on a temporary file next to ``path``, then rename it to ``path``.

    :param path: target path (``.suffix`` is added when it has none), or an open binary file,
        which is written directly
    :param suffix: default suffix, e.g. ``"zip"``
    :param write: writes the whole content to the given binary file
    """
    if not isinstance(path, (str, os.PathLike)):
        write(path)
        return
    final = _with_suffix(path, suffix)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent)
    try:
        with os.fdopen(fd, "wb") as file:
            write(file)
            file.flush()
            os.fsync(file.fileno())
        os.replace(tmp, final)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_save_zip(path: Union[PathLike, BinaryIO], save: Callable[[BinaryIO], None]) -> None:
    """Atomic ``model.save``: ``save`` is SB3's save applied to an open file."""
    atomic_write(path, "zip", save)


def atomic_save_replay_buffer(path: Union[PathLike, BinaryIO], buffers: dict[str, Any], verbose: int = 0) -> None:
    """Atomically pickle the hierarchy's buffers (a dict with ``REPLAY_BUFFER_KEYS``)."""
    atomic_write(path, "pkl", lambda file: save_to_pkl(file, buffers, verbose))


def check_replay_buffers(path: Union[PathLike, BinaryIO], n_low_level_policies: int, c: int, verbose: int = 0) -> dict[str, Any]:
    """Load buffers saved by ``save_replay_buffer`` and check they fit a model with this K and c.

    :raises ValueError: the file holds something else, or buffers of another K or c
    """
    buffers = load_from_pkl(path, verbose)
    if not isinstance(buffers, dict) or not all(key in buffers for key in REPLAY_BUFFER_KEYS):
        raise ValueError(
            f"{path} does not hold hierarchical replay buffers (expected a dict with keys {REPLAY_BUFFER_KEYS}, "
            f"as written by save_replay_buffer), got {type(buffers).__name__}"
        )
    for key, expected in (("n_low_level_policies", n_low_level_policies), ("c", c)):
        if buffers[key] != expected:
            raise ValueError(
                f"replay buffers in {path} were saved with {key}={buffers[key]}, but this model has {key}={expected}"
            )
    return buffers


def check_agent_zip(path: Union[PathLike, BinaryIO], algorithm_name: str) -> None:
    """Check that ``path`` is a complete agent ``.zip`` saved by ``algorithm_name`` before loading it.

    Reads only the archive's directory and its JSON ``data`` entry (nothing is unpickled).
    Open files are not checked (SB3 reads them as they are).

    :raises FileNotFoundError: no such file (with or without the ``.zip`` suffix)
    :raises ValueError: not a zip, truncated or corrupt, or saved by another algorithm
    """
    if not isinstance(path, (str, os.PathLike)):
        return
    candidate = pathlib.Path(path)
    if not candidate.exists():
        candidate = _with_suffix(path, "zip")
    if not candidate.exists():
        raise FileNotFoundError(f"no agent file at {path} (nor {candidate})")
    incomplete = f"{candidate} is not a complete agent archive (truncated, corrupt, or not written by {algorithm_name}.save())"
    if not zipfile.is_zipfile(candidate):
        raise ValueError(incomplete)
    try:
        with zipfile.ZipFile(candidate) as archive:
            corrupt = archive.testzip()
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError, EOFError) as error:
        raise ValueError(f"{incomplete}: {error}") from error
    if corrupt is not None:
        raise ValueError(f"{incomplete}: entry {corrupt!r} fails its CRC check")
    saved_by = data.get("algorithm_name")
    if saved_by != algorithm_name:
        hint = f"load it with {saved_by}.load()" if saved_by else "it was not saved by sb3-hrl2e"
        raise ValueError(f"{candidate} holds a {saved_by or 'non-sb3-hrl2e'} agent, not {algorithm_name}: {hint}")
