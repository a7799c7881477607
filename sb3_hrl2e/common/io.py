"""Saving that never destroys the previous file, and checked loading of replay buffers.

A save goes to a temporary file in the target's folder, is flushed to disk, and is renamed over the
target only when complete (``os.replace`` is atomic on POSIX and Windows), so a process killed
mid-save leaves the previous file as it was.

What loading trusts: an agent ``.zip`` (SB3's format) holds the networks and optimizer states as
``.pth`` files, which SB3 reads with ``torch.load(..., weights_only=True)`` (no code runs), and a
JSON ``data`` entry in which some values (the policy class, spaces, schedules) are cloudpickled:
deserialising those runs code from the file. ``load(path, safe=True)`` unpickles none of them
(:mod:`sb3_hrl2e.common.safe_load`). Replay buffers saved to ``.npz`` are arrays and JSON
(:mod:`sb3_hrl2e.common.buffer_files`); saved to any other path they are pickles (as in SB3), to
be loaded only from authors you trust. ``check_agent_zip`` rejects broken files and other
algorithms' agents before anything is read.
"""

from __future__ import annotations

import json
import os
import pathlib
import secrets
import stat
import zipfile
from typing import Any, BinaryIO, Callable, ClassVar, Optional, Union

from stable_baselines3.common.save_util import load_from_pkl, save_to_pkl

from sb3_hrl2e.common.buffer_files import read_buffers, read_header, write_buffers
from sb3_hrl2e.common.safe_load import readable_objects

PathLike = Union[str, os.PathLike]
#: the replay-buffer file of our run folders and checkpoints (pickle-free)
REPLAY_BUFFER_FILE = "replay_buffer.npz"
#: header key of a buffer file: the model's ``num_timesteps`` when the buffers were saved
BUFFER_STEP = "num_timesteps"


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
    tmp = final.with_name(f".{final.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    # O_EXCL: a new file of our own; mode 0o666 minus the umask, as open(path, "wb") would create
    # it (tempfile.mkstemp's files are 0o600); an existing target keeps its mode, as with open()
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    try:
        with os.fdopen(fd, "wb") as file:
            if final.exists():
                os.chmod(tmp, stat.S_IMODE(final.stat().st_mode))
            write(file)
            file.flush()
            os.fsync(file.fileno())
        os.replace(tmp, final)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def is_buffer_file(path: Any) -> bool:
    """Whether ``save_replay_buffer`` / ``load_replay_buffer`` use the pickle-free ``.npz`` format for ``path``."""
    return isinstance(path, (str, os.PathLike)) and pathlib.Path(path).suffix == ".npz"


def buffers_saved_at(path: PathLike) -> Optional[int]:
    """The step count recorded in the pickle-free buffer file at ``path`` (None: a file written
    before the step was recorded)."""
    step = read_header(path).get(BUFFER_STEP)
    return None if step is None else int(step)


def check_agent_zip(path: Union[PathLike, BinaryIO], algorithm_name: str) -> Union[pathlib.Path, BinaryIO]:
    """Check that ``path`` is a complete agent ``.zip`` saved by ``algorithm_name`` before loading
    it, and return the file it names (``path``, or ``path`` + ``.zip`` as SB3 finds it).

    Reads only the archive's directory and its JSON ``data`` entry (nothing is unpickled).
    Open files are not checked (SB3 reads them as they are).

    :raises FileNotFoundError: no such file (with or without the ``.zip`` suffix)
    :raises ValueError: not a zip, truncated or corrupt, or saved by another algorithm
    """
    if not isinstance(path, (str, os.PathLike)):
        return path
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
    return candidate


class CheckedSaveLoadMixin:
    """Atomic ``save`` / ``save_replay_buffer`` and checked ``load`` / ``load_replay_buffer`` for an
    SB3 algorithm with several replay buffers (put it before the SB3 base class).

    The replay-buffer file is one pickle holding every buffer named in ``replay_buffer_attributes``
    plus the settings in ``replay_buffer_settings``; loading refuses a file of another format or
    saved with other settings (e.g. another ensemble size K).
    """

    #: what kind of buffers the file holds (algorithms sharing a format share buffer files)
    replay_buffer_format: ClassVar[str]
    #: key in the file -> attribute holding that buffer
    replay_buffer_attributes: ClassVar[dict[str, str]]
    #: attributes that must match between the saving and the loading model
    replay_buffer_settings: ClassVar[tuple[str, ...]]

    @classmethod
    def load(cls, path: Any, env: Any = None, device: Any = "auto", custom_objects: Optional[dict[str, Any]] = None,
             safe: bool = False, **kwargs: Any) -> Any:
        """SB3's ``load``, after ``check_agent_zip`` has checked the file is a complete agent of this class.

        :param safe: unpickle nothing from the file: every pickled value is rebuilt from readable
            fields (:mod:`sb3_hrl2e.common.safe_load`), or the file is refused with the field's name
            (``UnsafeFieldError``, a ``ValueError``). Use it for agents someone else shared. The
            agent predicts exactly as after a normal load and can go on learning; what no readable
            field holds (the last observation, the episode-statistics windows) starts afresh.
        """
        agent_file = check_agent_zip(path, cls.__name__)
        if safe:
            if env is not None:
                env = cls._wrap_env(env, verbose=0)  # type: ignore[attr-defined]
            custom_objects = readable_objects(agent_file, cls, env, custom_objects)
        return super().load(path, env=env, device=device, custom_objects=custom_objects, **kwargs)  # type: ignore[misc]

    def save(self, path: Any, exclude: Any = None, include: Any = None) -> None:
        """SB3's ``save`` (every network and optimizer in one ``.zip``), written atomically."""
        self.algorithm_name = type(self).__name__
        parent = super()
        atomic_write(path, "zip", lambda file: parent.save(file, exclude=exclude, include=include))  # type: ignore[misc]

    def save_replay_buffer(self, path: Any) -> None:
        """Save every replay buffer of the model together, atomically: to a ``.npz`` path in the
        pickle-free format of :mod:`sb3_hrl2e.common.buffer_files` (what our run folders and
        checkpoints use), to any other path as one pickle (SB3's format; ``.pkl`` is added to a
        path without a suffix). The file records the step count they were saved at
        (:data:`BUFFER_STEP`, read by :func:`buffers_saved_at`)."""
        settings = {"format": self.replay_buffer_format, **{key: getattr(self, key) for key in self.replay_buffer_settings}}
        header = {**settings, BUFFER_STEP: int(self.num_timesteps)}  # type: ignore[attr-defined]
        buffers = self._replay_buffers()
        if is_buffer_file(path):
            atomic_write(path, "npz", lambda file: write_buffers(file, header, buffers))
            return
        atomic_write(path, "pkl", lambda file: save_to_pkl(file, {**header, **buffers}, getattr(self, "verbose", 0)))

    def _replay_buffers(self) -> dict[str, Any]:
        """Key in the file -> the model's buffer."""
        return {key: getattr(self, attr) for key, attr in self.replay_buffer_attributes.items()}

    def load_replay_buffer(self, path: Any, truncate_last_traj: bool = True) -> None:
        """Load buffers written by ``save_replay_buffer`` of a model with the same settings.

        A ``.npz`` file is read without unpickling anything, into this model's own buffers (which
        must have the same sizes). Any other file is unpickled: load pickles only from authors you trust.

        :raises ValueError: the file holds something else, or buffers saved with other settings
        """
        names = tuple(self.replay_buffer_attributes)
        pickle_free = is_buffer_file(path)
        if pickle_free:
            payload = read_header(path)
            holds_ours = set(payload.get("buffers", {})) == set(names)
        else:
            payload = load_from_pkl(path, getattr(self, "verbose", 0))
            holds_ours = isinstance(payload, dict) and all(k in payload for k in names)
        if not holds_ours or payload.get("format") != self.replay_buffer_format:
            raise ValueError(
                f"{path} does not hold {self.replay_buffer_format} replay buffers "
                f"(a file written by {type(self).__name__}.save_replay_buffer with {names})"
            )
        for key in self.replay_buffer_settings:
            expected = getattr(self, key)
            if payload.get(key) != expected:
                raise ValueError(f"replay buffers in {path} were saved with {key}={payload.get(key)!r}, but this model has {key}={expected!r}")
        if pickle_free:
            read_buffers(path, self._replay_buffers())
            return
        for key, attr in self.replay_buffer_attributes.items():
            payload[key].device = self.device  # type: ignore[attr-defined]
            setattr(self, attr, payload[key])
