"""Statistics over seeds of Agarwal et al., "Deep Reinforcement Learning at the Edge of the
Statistical Precipice" (NeurIPS 2021, https://arxiv.org/abs/2108.13264), computed with
``scipy.stats`` (their reference implementation, rliable, does not import beside pandas 3: its
``arch<8`` pin breaks; this module is named after its ``rliable/metrics.py``, and not
``statistics``, which would shadow Python's own module when a file of the package is run directly).

- the mean and the interquartile mean (IQM, Sec. 4.3 "Robust and Efficient Aggregate Metrics": the
  mean of the middle 50 % of the runs, ``scipy.stats.trim_mean(x, 0.25)``), each with a 95 %
  bootstrap confidence interval (Sec. 4.1 "Stratified Bootstrap Confidence Intervals"; with one
  task, as here, the strata are one and the bootstrap resamples the runs);
- the probability of improvement P(X > Y) (Sec. 4.3): the probability that a run of X scores
  higher than a run of Y, ties counting one half, i.e. the Mann-Whitney U statistic of X over Y
  divided by ``n_x n_y``; its interval resamples the runs of X and of Y independently;
- the first evaluation with a positive success rate of one run (the HRL2E paper's headline metric,
  Sec. V-B).

And over the episodes of one agent, not over seeds: the Wilson score interval of its success rate
(:func:`success_interval`; the episodes are independent trials of one agent, so the count of
successes is binomial).

The intervals are percentile bootstrap intervals (``method="percentile"``: the 2.5 % and 97.5 %
quantiles of the statistic over the resamples), the default of rliable's
``get_interval_estimates`` (github google-research/rliable, ``rliable/library.py``), with a fixed
seed so that a table is the same every time it is written. Where nothing can vary (one run,
every run the same score) the interval is the point estimate at both ends.

Scores are arrays with the runs (seeds) on axis 0.
"""

from __future__ import annotations

from typing import Callable, NamedTuple, Optional, Sequence

import numpy as np
import scipy.stats

CONFIDENCE = 0.95
#: resamples of an interval: rliable's ``get_interval_estimates`` default (``reps=50000``)
N_RESAMPLES = 50_000
#: resamples at each point of a curve's band: rliable's default for its curves of many points
#: (``create_performance_profile``, ``reps=2000``)
BAND_RESAMPLES = 2_000
SEED = 0
#: resampled values a band holds in memory at once (16 MB of floats): the resamples go in batches
BAND_VALUES_AT_ONCE = 2_000_000


class Estimate(NamedTuple):
    """A point estimate and its confidence interval ``[low, high]`` (floats, or arrays for a curve)."""

    point: float | np.ndarray
    low: float | np.ndarray
    high: float | np.ndarray


def _runs(scores: Sequence[float] | np.ndarray, name: str = "scores") -> np.ndarray:
    """``scores`` as a float array with at least one run on axis 0 and no NaN."""
    scores = np.asarray(scores, dtype=float)
    if scores.ndim == 0 or scores.shape[0] == 0:
        raise ValueError(f"{name} must hold at least one run (axis 0), got {scores!r}")
    if np.isnan(scores).any():
        raise ValueError(f"{name} holds NaN: give only the runs that have a score, got {scores!r}")
    return scores


def iqm(scores: Sequence[float] | np.ndarray, axis: int = 0) -> float | np.ndarray:
    """The interquartile mean (Sec. 4.3): the mean of the scores left after cutting 25 % of the
    runs at each end (``scipy.stats.trim_mean(scores, 0.25)``, as rliable's ``aggregate_iqm``;
    with fewer than 4 runs nothing is cut, with 4 the two middle ones remain)."""
    return scipy.stats.trim_mean(scores, 0.25, axis=axis)


def _bootstrap(samples: tuple[np.ndarray, ...], statistic: Callable[..., np.ndarray], n_resamples: int, seed: int,
               batch: Optional[int] = None) -> tuple[np.ndarray, np.ndarray]:
    """The percentile interval of ``statistic(*samples, axis=-1)`` (vectorized) over resamples of
    each sample's runs (axis 0), each sample resampled independently of the others."""
    result = scipy.stats.bootstrap(samples, statistic, n_resamples=n_resamples, batch=batch, vectorized=True, axis=0,
                                   confidence_level=CONFIDENCE, method="percentile", rng=np.random.default_rng(seed))
    return result.confidence_interval.low, result.confidence_interval.high


def _interval(scores: np.ndarray, statistic: Callable[..., np.ndarray], n_resamples: int, seed: int,
              batch: Optional[int] = None) -> Estimate:
    """``statistic`` over the runs of ``scores`` with its bootstrap interval; the point at both
    ends where every run has the same score (one run, or equal ones)."""
    point = statistic(scores, axis=0)
    if (scores == scores[0]).all():
        return Estimate(point, point, point)
    low, high = _bootstrap((scores,), statistic, n_resamples, seed, batch)
    return Estimate(point, low, high)


def mean_estimate(scores: Sequence[float] | np.ndarray, n_resamples: int = N_RESAMPLES, seed: int = SEED) -> Estimate:
    """The mean over runs with its 95 % percentile bootstrap interval (Sec. 4.1); one run, or runs
    that all score the same, give the mean at both ends of the interval.

    :param scores: (n_runs,) one score per run (seed)
    :raises ValueError: no run, or a NaN score
    """
    return Estimate(*map(float, _interval(_runs(scores), np.mean, n_resamples, seed)))


def iqm_estimate(scores: Sequence[float] | np.ndarray, n_resamples: int = N_RESAMPLES, seed: int = SEED) -> Estimate:
    """The IQM over runs (:func:`iqm`, Sec. 4.3) with its 95 % percentile bootstrap interval
    (Sec. 4.1); one run, or runs that all score the same, give the IQM at both ends.

    :param scores: (n_runs,) one score per run (seed)
    :raises ValueError: no run, or a NaN score
    """
    return Estimate(*map(float, _interval(_runs(scores), iqm, n_resamples, seed)))


def mean_band(curves: np.ndarray, n_resamples: int = BAND_RESAMPLES, seed: int = SEED) -> Estimate:
    """The mean curve over runs and its pointwise 95 % percentile bootstrap band (Sec. 4.1, as
    rliable's sample-efficiency curves): arrays of shape (E,); the band is the mean itself at points
    where every run has the same value (one run: everywhere).

    :param curves: (n_runs, E) one curve per run, on the same E points
    :raises ValueError: no run, or a NaN value
    """
    curves = _runs(curves, "curves")
    if curves.ndim != 2:
        raise ValueError(f"curves must be (n_runs, points), got shape {curves.shape}")
    point = curves.mean(axis=0)
    low, high = point.copy(), point.copy()
    varies = ~(curves == curves[0]).all(axis=0)
    if varies.any():
        batch = max(1, BAND_VALUES_AT_ONCE // curves.size)
        low[varies], high[varies] = _bootstrap((curves[:, varies],), np.mean, n_resamples, seed, batch)
    return Estimate(point, low, high)


def _improvement(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    """P(X > Y) of runs on the last axis of ``x`` (..., n_x) and ``y`` (..., n_y), broadcast over
    the leading axes: the share of pairs (x_i, y_j) with x_i > y_j, ties counting 1/2."""
    x, y = np.moveaxis(x, axis, -1)[..., :, None], np.moveaxis(y, axis, -1)[..., None, :]
    return ((x > y) + 0.5 * (x == y)).mean(axis=(-2, -1))


def probability_of_improvement(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray) -> float:
    """P(X > Y) (Sec. 4.3): the probability that a run of algorithm X scores higher than a run of Y,
    ``U / (n_x n_y)`` with ``U`` the Mann-Whitney U statistic of ``x`` over ``y`` (pairs with
    ``x_i > y_j`` count 1, ties 1/2), as rliable's ``probability_of_improvement`` on one task.

    :param x: (n_x,) one score per run of X
    :param y: (n_y,) one score per run of Y
    :raises ValueError: no run in ``x`` or ``y``, or a NaN score
    """
    x, y = _runs(x, "x"), _runs(y, "y")
    return float(scipy.stats.mannwhitneyu(x, y, alternative="greater").statistic / (len(x) * len(y)))


def improvement_estimate(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray, n_resamples: int = N_RESAMPLES,
                         seed: int = SEED) -> Estimate:
    """P(X > Y) (:func:`probability_of_improvement`) with its 95 % percentile bootstrap interval,
    the runs of X and of Y resampled independently (rliable's ``StratifiedIndependentBootstrap``).
    A side with one run is kept as it is (resampling it gives it back); with one run on both sides,
    or where every run of both scores the same, the interval is the point at both ends.

    :param x: (n_x,) one score per run of X
    :param y: (n_y,) one score per run of Y
    :raises ValueError: no run in ``x`` or ``y``, or a NaN score
    """
    x, y = _runs(x, "x"), _runs(y, "y")
    point = probability_of_improvement(x, y)
    if (np.concatenate([x, y]) == x[0]).all() or (len(x) == 1 and len(y) == 1):
        return Estimate(point, point, point)
    if len(x) == 1:
        low, high = _bootstrap((y,), lambda ys, axis: _improvement(x, ys, axis), n_resamples, seed)
    elif len(y) == 1:
        low, high = _bootstrap((x,), lambda xs, axis: _improvement(xs, y, axis), n_resamples, seed)
    else:
        low, high = _bootstrap((x, y), _improvement, n_resamples, seed)
    return Estimate(point, float(low), float(high))


def first_success(steps: Sequence[int] | np.ndarray, rates: Sequence[float] | np.ndarray) -> Optional[int]:
    """The step of a run's first evaluation with a positive success rate (the HRL2E paper, Sec. V-B:
    when an algorithm "first" reaches the goal), or None when no evaluation of the run has one.

    :param steps: (E,) the steps of the run's evaluations, increasing
    :param rates: (E,) its success rate at each
    """
    steps, rates = np.asarray(steps), np.asarray(rates, dtype=float)
    if steps.shape != rates.shape:
        raise ValueError(f"steps and rates must have the same shape, got {steps.shape} and {rates.shape}")
    positive = steps[rates > 0]
    return int(positive[0]) if positive.size else None


def success_interval(successes: Sequence[bool], confidence: float = CONFIDENCE) -> Estimate:
    """An agent's success rate over its episodes with the Wilson score interval of a binomial
    proportion (Wilson 1927; ``scipy.stats.binomtest(k, n).proportion_ci(method="wilson")``), which
    stays inside [0, 1] and, unlike the normal approximation, is not empty at 0 or n successes.

    :param successes: (n_episodes,) whether each episode reached the target
    :raises ValueError: no episode
    """
    n = len(successes)
    if n == 0:
        raise ValueError("successes must hold at least one episode")
    k = int(np.count_nonzero(successes))
    interval = scipy.stats.binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    return Estimate(k / n, float(interval.low), float(interval.high))
