"""sb3_hrl2e.zoo.metrics: Agarwal et al. (NeurIPS 2021) metrics against hand-computed values."""

import numpy as np
import pytest
import scipy.stats

from sb3_hrl2e.zoo.metrics import (
    first_success,
    improvement_estimate,
    iqm,
    iqm_estimate,
    mean_band,
    mean_estimate,
    probability_of_improvement,
    success_interval,
)


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm([1, 2, 3, 4]) == 2.5  # cuts 1 and 4
    assert iqm([0, 0, 0.8, 0.9, 1.0, 10, 10, 10]) == pytest.approx((0.8 + 0.9 + 1.0 + 10) / 4)
    assert iqm([0.2, 0.9, 0.4]) == pytest.approx(0.5)  # fewer than 4 runs: nothing is cut
    assert iqm([5.0]) == 5.0


def test_probability_of_improvement_counts_pairs_and_half_ties():
    # pairs (x, y): (1,0) 1, (1,3) 0, (2,0) 1, (2,3) 0 -> 2 / 4
    assert probability_of_improvement([1, 2], [0, 3]) == 0.5
    # (1,1) 1/2, (1,0) 1, (2,1) 1, (2,0) 1 -> 3.5 / 4
    assert probability_of_improvement([1, 2], [1, 0]) == 0.875
    assert probability_of_improvement([0.8, 0.9], [0.1, 0.2, 0.3]) == 1.0
    assert probability_of_improvement([0.1], [0.8, 0.9]) == 0.0
    assert probability_of_improvement([0, 0, 0], [0, 0]) == 0.5
    # and it is the complement of P(Y > X)
    x, y = np.random.default_rng(1).random((2, 5)).round(1)
    assert probability_of_improvement(x, y) + probability_of_improvement(y, x) == pytest.approx(1.0)


def test_intervals_contain_the_point_and_repeat_with_the_seed():
    scores = [0.0, 0.1, 0.75, 0.8, 0.95]
    for estimate in (mean_estimate, iqm_estimate):
        point, low, high = estimate(scores, n_resamples=2000)
        assert low < point < high and 0 <= low and high <= 0.95
        assert estimate(scores, n_resamples=2000) == (point, low, high)
        assert estimate(scores, n_resamples=2000, seed=1) != (point, low, high)
    assert mean_estimate(scores).point == pytest.approx(0.52)
    assert iqm_estimate(scores).point == pytest.approx((0.1 + 0.75 + 0.8) / 3)  # 25 % of 5 runs: one cut at each end


def test_two_runs_give_the_interval_of_their_resamples():
    # resampled means of [0, 1]: 0 (1/4), 0.5 (1/2), 1 (1/4): the 2.5 % and 97.5 % quantiles are 0 and 1
    assert mean_estimate([0.0, 1.0], n_resamples=2000) == (0.5, 0.0, 1.0)


def test_one_run_or_equal_runs_give_the_point_at_both_ends():
    assert mean_estimate([0.4]) == (0.4, 0.4, 0.4)
    assert iqm_estimate([0.3, 0.3, 0.3]) == (0.3, 0.3, 0.3)
    assert improvement_estimate([0.5], [0.2]) == (1.0, 1.0, 1.0)
    assert improvement_estimate([0.0, 0.0], [0.0, 0.0, 0.0]) == (0.5, 0.5, 0.5)


def test_improvement_interval_resamples_both_sides():
    x, y = [0.6, 0.8, 0.9, 0.1, 0.7], [0.0, 0.15, 0.2, 0.8, 0.05]
    point, low, high = improvement_estimate(x, y, n_resamples=4000)
    assert point == pytest.approx(scipy.stats.mannwhitneyu(x, y).statistic / 25) and point == 0.78
    assert low < point < high <= 1.0
    assert improvement_estimate(x, y, n_resamples=4000) == (point, low, high)
    # one run of X: only Y's runs are resampled. X = 0.18 beats 3 of Y's 5 runs (P = 0.6); a resample
    # holds k of those 3 with k ~ Binomial(5, 0.6): P(k = 0) = 0.01 < 2.5 % < P(k <= 1), P(k = 5) = 0.08
    point, low, high = improvement_estimate([0.18], y, n_resamples=4000)
    assert point == 0.6 and (low, high) == pytest.approx((0.2, 1.0))


def test_a_band_follows_the_curves_and_is_flat_where_they_agree():
    curves = np.array([[0.0, 0.0, 0.25, 1.0], [0.0, 1.0, 0.25, 1.0]])
    point, low, high = mean_band(curves)
    np.testing.assert_allclose(point, [0.0, 0.5, 0.25, 1.0])
    np.testing.assert_allclose(low, [0.0, 0.0, 0.25, 1.0])  # at point 1 the resampled means are 0, 0.5 or 1
    np.testing.assert_allclose(high, [0.0, 1.0, 0.25, 1.0])
    one = mean_band(curves[:1])
    np.testing.assert_allclose(one.low, curves[0])
    np.testing.assert_allclose(one.high, curves[0])


def test_bad_scores_are_refused_with_what_was_wrong():
    with pytest.raises(ValueError, match="at least one run"):
        mean_estimate([])
    with pytest.raises(ValueError, match="NaN"):
        iqm_estimate([0.1, float("nan")])
    with pytest.raises(ValueError, match=r"y must hold at least one run"):
        improvement_estimate([0.1], [])
    with pytest.raises(ValueError, match=r"\(n_runs, points\)"):
        mean_band(np.zeros(3))


def test_first_success_is_the_first_positive_evaluation():
    assert first_success([10, 20, 30, 40], [0.0, 0.0, 0.05, 0.0]) == 30
    assert first_success([10, 20], [0.0, 0.0]) is None
    with pytest.raises(ValueError, match="same shape"):
        first_success([10, 20], [0.0])


def test_the_success_interval_is_wilsons_score_interval():
    # Wilson's interval by its formula: (p + z^2 / 2n +- z sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n)
    z = scipy.stats.norm.ppf(0.975)
    for k, n in [(65, 100), (82, 100), (1, 10)]:
        p = k / n
        half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))
        low, high = ((p + z**2 / (2 * n)) + np.array([-half, half])) / (1 + z**2 / n)
        estimate = success_interval([True] * k + [False] * (n - k))
        assert estimate.point == p and estimate.low == pytest.approx(low) and estimate.high == pytest.approx(high)
    assert [round(v, 2) for v in success_interval([True] * 65 + [False] * 35)] == [0.65, 0.55, 0.74]
    all_five = success_interval([True] * 5)
    assert all_five.point == all_five.high == 1.0 and round(all_five.low, 2) == 0.57  # not [1, 1]
    none = success_interval([False] * 20)
    assert none.point == none.low == 0.0 and 0.15 < none.high < 0.17
    with pytest.raises(ValueError, match="at least one episode"):
        success_interval([])
