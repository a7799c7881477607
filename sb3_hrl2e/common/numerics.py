"""Stop training on the first non-finite loss instead of silently training on NaN."""

from __future__ import annotations

import torch as th


class NonFiniteError(FloatingPointError):
    """A loss or value became NaN or infinite; the message names the network and the step."""


def check_finite(value: th.Tensor, name: str, step: int) -> None:
    """Raise ``NonFiniteError`` if ``value`` has a NaN or an infinity.

    :param value: a loss (scalar) or a tensor of values
    :param name: what it is, e.g. ``"low-level critic loss"``
    :param step: the environment step (``num_timesteps``) at which it was computed
    """
    if not bool(th.isfinite(value).all()):
        raise NonFiniteError(
            f"{name} is not finite ({value.detach().flatten()[:4].tolist()}) at step {step}: training stopped; "
            "the last saved checkpoint is untouched. Look for NaN/inf rewards or observations, or lower the learning rates."
        )
