"""What a long rl-baselines3-zoo run needs to continue after it was killed: checkpoints that keep
the replay buffers, and ``-i`` that continues the step count instead of restarting it."""

from __future__ import annotations

import contextlib
import functools
import os
from typing import Iterator

from rl_zoo3.exp_manager import ExperimentManager
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import CheckpointCallback


class ResumableCheckpointCallback(CheckpointCallback):
    """SB3's ``CheckpointCallback`` that also writes every replay buffer of the model to
    ``<save_path>/replay_buffer.pkl`` at each checkpoint, where the zoo's ``-i <checkpoint>.zip``
    looks for it (the zoo alone saves the buffers only when training ends). The write is atomic,
    so a kill during it leaves the previous buffers in place.
    """

    def _on_step(self) -> bool:
        result = super()._on_step()
        if self.n_calls % self.save_freq == 0:
            self.model.save_replay_buffer(os.path.join(self.save_path, "replay_buffer.pkl"))
        return result


class ContinuingExperimentManager(ExperimentManager):
    """The zoo's ``ExperimentManager`` for runs that may be killed and continued:

    - ``-i`` continues the loaded agent's step count (``learn(..., reset_num_timesteps=False)``):
      the warm-up, the Gates' warm-up and the logged evaluation steps go on from where the run
      stopped, and ``-n`` counts the steps added. The zoo itself restarts the count at 0, which
      would replay the random warm-up of a resumed run;
    - with ``--save-replay-buffer``, checkpoints are :class:`ResumableCheckpointCallback`.
    """

    def create_callbacks(self) -> None:
        super().create_callbacks()
        if self.save_replay_buffer:
            self.callbacks = [
                ResumableCheckpointCallback(c.save_freq, c.save_path, c.name_prefix, verbose=c.verbose)
                if type(c) is CheckpointCallback
                else c
                for c in self.callbacks
            ]

    def learn(self, model: BaseAlgorithm) -> None:
        if not self.continue_training:
            return super().learn(model)
        with continuing_step_count(type(model)):
            super().learn(model)


@contextlib.contextmanager
def continuing_step_count(algorithm_class: type[BaseAlgorithm]) -> Iterator[None]:
    """While open, ``algorithm_class.learn`` continues the step count (``reset_num_timesteps=False``).
    Set on the class, not on the model: an instance attribute would be pickled into every checkpoint
    saved during training, with the model and its open log files (which fails)."""
    own = "learn" in vars(algorithm_class)
    learn = algorithm_class.learn
    algorithm_class.learn = functools.partialmethod(learn, reset_num_timesteps=False)
    try:
        yield
    finally:
        if own:
            algorithm_class.learn = learn
        else:
            del algorithm_class.learn
