"""One sweep trial: ``sb3_hrl2e.zoo.train`` of one (algorithm, env, seed) in the zoo's layout, reporting
each evaluation to Ray Tune and checkpointing into it.

Every ``checkpoint_freq`` steps the trial reports a Tune checkpoint holding the model
(``rl_model_<n>_steps.zip``), its replay buffers (``replay_buffer.npz``), the evaluations so far
(``evaluations.npz`` and any ``evaluations_<protocol>.npz``) and ``progress.json`` (steps done, steps in all). A trial that Tune restarts
(after a crash, or on ``sb3-hrl2e sweep --resume``) continues from its latest checkpoint with the
zoo's ``-i``: in the same run folder, with the buffers and the step count of the checkpoint, for the
steps left, and with the checkpoint's evaluations loaded into the run's ``ProtocolEvalCallback`` so
that the run's evaluations files go on where the checkpoint was (later evaluations of the lost attempt are
evaluated again, not kept twice).
"""

from __future__ import annotations

import functools
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Optional

from ray import tune
from stable_baselines3.common.callbacks import BaseCallback

from sb3_hrl2e.zoo import train
from sb3_hrl2e.common.callbacks import ProtocolEvalCallback
from sb3_hrl2e.common.io import REPLAY_BUFFER_FILE
from sb3_hrl2e.common.resume import ContinuingExperimentManager
from sb3_hrl2e.zoo.sweep.grid import run_id, trial_argv

PROGRESS = "progress.json"
EVALUATIONS = "evaluations.npz"


def run_trial(config: dict[str, Any]) -> None:
    """Tune's trainable: train the cell in ``config`` (see :mod:`sb3_hrl2e.zoo.sweep.grid`), from Tune's
    latest checkpoint of the trial when there is one. Runs in the directory the sweep was started
    from when this node has it, so relative paths in the zoo options mean what they meant there."""
    if os.path.isdir(config["cwd"]):
        os.chdir(config["cwd"])
    manager = functools.partial(TrialExperimentManager, run_id=run_id(config), checkpoint_freq=config["checkpoint_freq"])
    checkpoint = tune.get_checkpoint()
    if checkpoint is None:
        return train.main(trial_argv(config), manager)
    with checkpoint.as_directory() as folder:
        with open(os.path.join(folder, PROGRESS)) as f:
            progress = json.load(f)
        done, total = progress["num_timesteps"], progress["total_timesteps"]
        print(f"continuing from the checkpoint at {done} of {total} steps")
        argv = [*trial_argv(config), "-i", os.path.join(folder, checkpoint_name(done)), "-n", str(total - done)]
        evaluations = folder if os.path.isfile(os.path.join(folder, EVALUATIONS)) else None
        train.main(argv, functools.partial(manager, evaluations=evaluations))


def checkpoint_name(num_timesteps: int) -> str:
    """The model's file in a Tune checkpoint (the zoo's checkpoint name)."""
    return f"rl_model_{num_timesteps}_steps.zip"


class TrialExperimentManager(ContinuingExperimentManager):
    """The zoo's experiment of one trial: in the run folder the sweep gave the trial
    (``<env name>_<run_id>``) instead of the next free one, with a :class:`TuneReportCallback`
    after the evaluation callback (:class:`~sb3_hrl2e.common.callbacks.ProtocolEvalCallback`).

    :param run_id: the zoo run id of the trial's folder
    :param checkpoint_freq: steps between Tune checkpoints
    :param evaluations: a folder with the evaluations files to continue (the checkpoint's, when
        continuing one)
    """

    def __init__(self, *args: Any, run_id: int, checkpoint_freq: int, evaluations: Optional[str] = None, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.save_path = os.path.join(self.log_path, f"{self.env_name}_{run_id}")
        self.params_path = f"{self.save_path}/{self.env_name}"
        self.checkpoint_freq = checkpoint_freq
        self.evaluations = evaluations

    def create_callbacks(self) -> None:
        super().create_callbacks()
        eval_callback = next((c for c in self.callbacks if isinstance(c, ProtocolEvalCallback)), None)
        if eval_callback is not None and self.evaluations:
            eval_callback.load_evaluations(self.evaluations)
        self.tune_callback = TuneReportCallback(eval_callback, self.checkpoint_freq)
        self.callbacks.append(self.tune_callback)

    def learn(self, model: Any) -> None:
        super().learn(model)
        self.tune_callback.finish()


class TuneReportCallback(BaseCallback):
    """Reports to Tune after each evaluation of the run's ``ProtocolEvalCallback`` (which must come
    before it in the callback list) and every ``checkpoint_freq`` steps with a checkpoint (see the module's
    docstring); the metrics are the latest evaluation's: ``success_rate``, ``mean_return``,
    ``best_success_rate`` (over all evaluations so far) at ``timesteps_total`` env steps of the
    trial's ``total_timesteps``.

    :param eval_callback: the run's ``ProtocolEvalCallback``, or ``None`` when the run does not evaluate
    :param checkpoint_freq: steps between checkpoints (at multiples of it, never at the last step)
    """

    def __init__(self, eval_callback: Optional[ProtocolEvalCallback], checkpoint_freq: int):
        super().__init__()
        self.eval_callback = eval_callback
        self.checkpoint_freq = checkpoint_freq

    def _on_training_start(self) -> None:
        self.total_timesteps = int(self.locals["total_timesteps"])  # with the steps of a continued run
        self.n_reported = self._n_evaluations()
        self.last_checkpoint = self.num_timesteps // self.checkpoint_freq

    def _n_evaluations(self) -> int:
        return len(self.eval_callback.evaluations) if self.eval_callback is not None else 0

    def _on_step(self) -> bool:
        checkpoint_due = self.num_timesteps // self.checkpoint_freq > self.last_checkpoint
        if checkpoint_due and self.num_timesteps < self.total_timesteps:
            self.last_checkpoint = self.num_timesteps // self.checkpoint_freq
            self._report(checkpoint=True)
        elif self._n_evaluations() > self.n_reported:
            self._report()
        return True

    def finish(self) -> None:
        """After training: evaluate the final model unless the last evaluation was at the last step
        (so every trial has a final success rate), and report it. A run that stopped short (the zoo
        ends training quietly on ``KeyboardInterrupt``) raises, so that Tune does not count it done."""
        if self.num_timesteps < self.total_timesteps:
            raise RuntimeError(f"training stopped at step {self.num_timesteps} of {self.total_timesteps}")
        ev = self.eval_callback
        if ev is not None and (not ev.evaluations or ev.evaluations[-1][0] != self.num_timesteps):
            ev.evaluate()
        if self._n_evaluations() > self.n_reported:
            self._report()

    def metrics(self) -> dict[str, float]:
        """The latest evaluation (NaN before the first one, or without ``is_success`` in the env's info)."""
        metrics = {"timesteps_total": self.num_timesteps, "total_timesteps": self.total_timesteps, "success_rate": math.nan,
                   "mean_return": math.nan, "best_success_rate": math.nan}
        ev = self.eval_callback
        if ev is not None and ev.evaluations:
            metrics["mean_return"] = ev.evaluations[-1][1].mean_return
            rates = [result.success_rate for _, result in ev.evaluations]
            metrics["success_rate"], metrics["best_success_rate"] = rates[-1], max(rates)
        return metrics

    def _report(self, checkpoint: bool = False) -> None:
        self.n_reported = self._n_evaluations()
        if not checkpoint:
            return tune.report(self.metrics())
        with tempfile.TemporaryDirectory() as folder:
            self.model.save(os.path.join(folder, checkpoint_name(self.num_timesteps)))
            self.model.save_replay_buffer(os.path.join(folder, REPLAY_BUFFER_FILE))
            if self._n_evaluations():
                self.eval_callback.save_evaluations(folder)
            progress = {"num_timesteps": self.num_timesteps, "total_timesteps": self.total_timesteps}
            Path(folder, PROGRESS).write_text(json.dumps(progress))
            tune.report(self.metrics(), checkpoint=tune.Checkpoint.from_directory(folder))
