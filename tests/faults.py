"""Faults to inject into zoo runs (the zoo's ``callback`` hyperparameter names a class by its path)."""

import json

from stable_baselines3.common.callbacks import BaseCallback


class CrashOnce(BaseCallback):
    """Raises ``RuntimeError`` at step ``at_step`` of the first run that gets there: that run creates
    ``marker`` (exclusively, so one run of several in parallel) with its algorithm and seed."""

    def __init__(self, at_step: int, marker: str):
        super().__init__()
        self.at_step = at_step
        self.marker = marker

    def _on_step(self) -> bool:
        if self.num_timesteps == self.at_step:
            try:
                with open(self.marker, "x") as f:
                    json.dump({"algo": type(self.model).__name__.lower(), "seed": self.model.seed}, f)
            except FileExistsError:
                return True
            raise RuntimeError(f"injected crash at step {self.at_step}")
        return True
