"""Progress of a long command (steps trained, frames recorded, episodes played, a sweep's trials) on
stderr: a live bar when stderr is a terminal; where it goes to a file or a pipe, a few lines, so that a
log stays short.

A live bar redraws itself many times a second; written to a file, every redraw is kept (``video``
wrote 161 lines for 200 frames). Off a terminal, :func:`open_progress` writes one line at the start,
one at each quarter done and one at the end, however many steps there are.
"""

from __future__ import annotations

import contextlib
import sys
import time
from typing import IO, Any, Iterator, Optional

from stable_baselines3.common.callbacks import BaseCallback, ProgressBarCallback

#: the percentages a log gets a line at, between the start and the end lines
MILESTONES = (25, 50, 75)


def is_terminal(stream: IO[str]) -> bool:
    """Whether ``stream`` is an interactive terminal (a file, a pipe or a capture is not)."""
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def duration(seconds: float) -> str:
    """``seconds`` as a log reads it: ``42 s``, ``12 min``, ``2 h 05 min``."""
    if seconds < 59.5:
        return f"{seconds:.0f} s"
    minutes = round(seconds / 60)
    return f"{minutes} min" if minutes < 60 else f"{minutes // 60} h {minutes % 60:02d} min"


def per_time(rate: float, unit: str) -> str:
    """``rate`` (per second) of ``unit`` in the largest of per s, per min, per h that gives at least one."""
    if rate >= 1:
        return f"{rate:.3g} {unit}s/s"
    if rate * 60 >= 1:
        return f"{rate * 60:.3g} {unit}s/min"
    return f"{rate * 3600:.3g} {unit}s/h"


class LineProgress:
    """Progress as a few whole lines: ``<desc>: started (<total> <unit>s)``, ``<desc>: 25% (...),
    about <t> left`` at each of :data:`MILESTONES` reached (at the rate so far), and ``<desc>: done, <n> of <total> <unit>s in <t> s``
    at :meth:`close`, with the rate (fewer than ``total`` when the work ended early, e.g. an episode that ended).
    ``initial`` steps were done before (a resumed sweep): the milestones they passed get no line."""

    def __init__(self, total: float, desc: str, unit: str, stream: IO[str], initial: float = 0):
        self.total, self.desc, self.unit, self.stream = total, desc, unit, stream
        self.n, self.initial, self.start = initial, initial, time.monotonic()
        self.next_milestone = sum(100 * initial >= milestone * total for milestone in MILESTONES)
        self._print(f"started ({total:g} {unit}{'' if total == 1 else 's'}{f', {initial:g} done before' if initial else ''})")

    def _print(self, text: str) -> None:
        print(f"{self.desc}: {text}", file=self.stream, flush=True)

    def update(self, n: float = 1) -> None:
        """Count ``n`` more steps; print a line for each milestone they reach."""
        self.n += n
        while self.next_milestone < len(MILESTONES) and 100 * self.n >= MILESTONES[self.next_milestone] * self.total:
            self._print(f"{MILESTONES[self.next_milestone]}% ({self.n:g} of {self.total:g} {self.unit}s){self._time_left()}")
            self.next_milestone += 1

    def _time_left(self) -> str:
        """``", about <t> left"`` at the rate so far (steps done before not counted), or ``""`` before any rate."""
        done, elapsed = self.n - self.initial, time.monotonic() - self.start
        if done <= 0 or elapsed <= 0:
            return ""
        return f", about {duration((self.total - self.n) * elapsed / done)} left"

    def close(self) -> None:
        """The end line, with the steps done and the time taken."""
        elapsed = time.monotonic() - self.start
        rate = f", {per_time((self.n - self.initial) / elapsed, self.unit)}" if elapsed > 0 else ""
        self._print(f"done, {self.n:g} of {self.total:g} {self.unit}s in {elapsed:.0f} s{rate}")


def open_progress(total: float, desc: str, unit: str, stream: Optional[IO[str]] = None, initial: float = 0,
                  fractional: bool = False) -> Any:
    """A progress display for ``total`` steps of ``unit`` (singular, e.g. ``"frame"``), ``initial`` of
    them done already, on ``stream`` (default: ``sys.stderr``, where tqdm writes): tqdm's live bar
    when the stream is a terminal, a :class:`LineProgress` otherwise. Call its ``update(n)`` after
    ``n`` more steps and its ``close()`` at the end. ``fractional``: steps come in fractions (a
    sweep's trials), which the bar then shows to three figures."""
    stream = sys.stderr if stream is None else stream
    if is_terminal(stream):
        from tqdm import tqdm

        return tqdm(total=total, desc=desc, unit=unit, file=stream, initial=initial, unit_scale=fractional)
    return LineProgress(total, desc, unit, stream, initial)


@contextlib.contextmanager
def progress(total: float, desc: str, unit: str, stream: Optional[IO[str]] = None) -> Iterator[Any]:
    """:func:`open_progress` as a context: yields the display, closed when the work ends (off a
    terminal, the end line is written only when it ends without an error)."""
    display = open_progress(total, desc, unit, stream)
    yield display
    display.close()


class TrainingProgress(BaseCallback):
    """``learn(progress_bar=True)`` or ``train --progress`` into a log file or a pipe: the steps still
    to train as :class:`LineProgress` lines on stderr (``training: 25% (2500 of 10000 steps)``, and an
    end line with the time and steps/s), where SB3's live bar would leave its last state once, with a
    rate over its last 30 s only: after an evaluation of more than 30 s at the last step, ``? it/s``.
    :func:`progress_callback` picks it or SB3's bar."""

    def __init__(self, stream: Optional[IO[str]] = None):
        super().__init__()
        self.stream = stream
        self.display: Optional[LineProgress] = None

    def _on_training_start(self) -> None:
        # learn() counts total_timesteps from 0, or from the steps done before when it continues a run
        total = self.locals["total_timesteps"] - self.model.num_timesteps
        self.display = LineProgress(total, "training", "step", sys.stderr if self.stream is None else self.stream)

    def _on_step(self) -> bool:
        self.display.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        # the zoo calls this a second time after learn(), or the only time when learn() was interrupted
        if self.display is not None:
            self.display.close()
            self.display = None


def progress_callback() -> BaseCallback:
    """The training progress display where SB3 or the zoo would put its bar (``learn(progress_bar=True)``,
    ``train --progress``): that bar when stdout, where rich draws it, is a terminal; otherwise
    :class:`TrainingProgress` (``train ... > train.log``, ``| tee train.log``: stdout a file or a pipe,
    whatever stderr is)."""
    return ProgressBarCallback() if is_terminal(sys.stdout) else TrainingProgress()
