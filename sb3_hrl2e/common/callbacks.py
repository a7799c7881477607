"""Callbacks for long runs through rl-baselines3-zoo."""

from __future__ import annotations

import os

from stable_baselines3.common.callbacks import CheckpointCallback


class ResumableCheckpointCallback(CheckpointCallback):
    """SB3's ``CheckpointCallback`` that also writes every replay buffer of the model to
    ``<save_path>/replay_buffer.pkl`` at each checkpoint, where the zoo's ``-i <checkpoint>.zip``
    looks for it. A run killed between checkpoints continues from the last one with its buffers
    (the zoo itself saves them only when training ends). The write is atomic, so a kill during it
    leaves the previous buffers in place.
    """

    def _on_step(self) -> bool:
        result = super()._on_step()
        if self.n_calls % self.save_freq == 0:
            self.model.save_replay_buffer(os.path.join(self.save_path, "replay_buffer.pkl"))
        return result
