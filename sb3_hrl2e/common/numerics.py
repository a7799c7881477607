"""Numerical hygiene of training: stop on the first non-finite loss instead of silently training on
NaN, and keep subnormal numbers out of the optimizers' state."""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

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


def zero_subnormal_state(optimizer: th.optim.Optimizer) -> None:
    """Set to zero every entry of ``optimizer``'s state tensors whose magnitude is below the dtype's
    smallest normal number (1.2e-38 in float32).

    Why: Adam's first moment of a parameter whose gradient is exactly zero (the weights of a dead
    ReLU unit, common in these critics) decays by beta1 = 0.9 per step into the subnormal range,
    and there it sticks: 0.9 times the smallest subnormal rounds back to itself. On x86 CPUs every
    operation on a subnormal takes a slow microcode path, so a critic with many dead units trains
    up to 1.5x slower as the run goes on (measured in docs/benchmarks.md). Zeroing them changes each
    Adam update by less than ``lr * 1.2e-38 / eps``, and a zero moment stays zero while the
    gradient does. (``subnormals_flushed`` does this as it happens on the training thread; this pass
    also catches what other intra-op threads computed.)
    """
    for state in optimizer.state.values():
        for value in state.values():
            if isinstance(value, th.Tensor) and value.is_floating_point() and value.dim() > 0:
                value.masked_fill_(value.abs() < th.finfo(value.dtype).tiny, 0.0)


def subnormals_are_flushed() -> bool:
    """Whether this thread's CPU flushes subnormal results to zero (``torch.set_flush_denormal``)."""
    return bool(th.tensor([2.0**-126]) / 4 == 0)


@contextmanager
def subnormals_flushed() -> Iterator[None]:
    """Flush subnormal floats to zero on this thread (x86 FTZ/DAZ) inside the block, then restore the
    previous mode.

    Training makes subnormals as it goes (moments and gradients of dead ReLU units decaying towards
    zero), and each operation on one takes a slow microcode path: without this, an HRL2E run on
    AntMaze slowed from 21 to 35 ms per step within 1500 updates (docs/benchmarks.md). Values below
    1.2e-38 (float32) become 0; nothing else changes. ``torch.set_flush_denormal`` sets the mode of
    the calling thread only: with several torch threads, the others keep subnormals (see
    ``zero_subnormal_state``). Where the CPU has no such mode, nothing happens.
    """
    previous = subnormals_are_flushed()
    th.set_flush_denormal(True)
    try:
        yield
    finally:
        th.set_flush_denormal(previous)
