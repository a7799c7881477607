"""The sweep's progress, in place of Tune's own reports: Tune prints its trial table every 30 s and
a table for every result a trial reports, which in a log file is thousands of lines for the
paper's grid. :class:`SweepProgress` shows one display (:mod:`sb3_hrl2e.common.progress`: a live
bar on a terminal, a few lines in a log) of the grid's environment steps, counted in trials, and
one line for a trial that crashes (and is restarted) or fails."""

from __future__ import annotations

import sys
from typing import Any, Optional, Sequence

from ray import tune

from sb3_hrl2e.common.progress import open_progress


def trials_done(trials: Sequence[Any]) -> float:
    """The grid's progress counted in trials: 1 for a finished trial, else the fraction of its
    steps its last report reached (``timesteps_total`` of ``total_timesteps``; 0 before one)."""
    done = 0.0
    for trial in trials:
        if trial.status == "TERMINATED":
            done += 1
        elif trial.last_result.get("total_timesteps"):
            done += min(1.0, trial.last_result["timesteps_total"] / trial.last_result["total_timesteps"])
    return done


class SweepProgress(tune.Callback):
    """A Tune callback showing the sweep's progress on stderr (see the module). It holds no state
    across a save: Tune keeps the callbacks with the experiment, and a resumed sweep opens its
    display anew, counting what its trials did before."""

    def __init__(self) -> None:
        self.display: Optional[Any] = None
        self.n_trials = 0

    def __getstate__(self) -> dict:
        return {}

    def __setstate__(self, state: dict) -> None:
        self.__init__()

    def setup(self, stop: Any = None, num_samples: Optional[int] = None, total_num_samples: Optional[int] = None,
              **info: Any) -> None:
        """Tune tells the grid's size before its trials exist (they are made as they start)."""
        self.n_trials = total_num_samples or 0

    def _show(self, trials: Sequence[Any]) -> None:
        done = trials_done(trials)
        if self.display is None:
            total = max(self.n_trials, len(trials))
            self.display = open_progress(total, "sweep", "trial", initial=done, fractional=True)
        else:
            self.display.update(done - self.display.n)

    def on_trial_start(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
        if self.display is None:
            self._show(trials)

    def on_trial_result(self, iteration: int, trials: list, trial: Any, result: dict, **info: Any) -> None:
        self._show(trials)

    def on_trial_complete(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
        self._show(trials)

    def on_trial_recover(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
        print(f"sweep: trial {trial} crashed; restarting it from its latest checkpoint", file=sys.stderr, flush=True)

    def on_trial_error(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
        print(f"sweep: trial {trial} failed; its error is in {trial.error_file}", file=sys.stderr, flush=True)

    def on_experiment_end(self, trials: list, **info: Any) -> None:
        if self.display is not None:
            self._show(trials)
            self.display.close()
            self.display = None
