import warnings

import numpy as np
import pytest
from rliable import metrics
from scipy import stats

from perlin_rl.metrics.statistics import (
    fisher_exact,
    holm,
    iqm,
    iqm_ci,
    iqm_curve_ci,
    mcnemar_exact,
    mean_se,
    normalize_to_best,
    rank_sum_test,
    sign_test,
    solve_rate_ci,
)


def test_iqm_is_the_mean_of_the_middle_half_as_rliable_computes_it():
    assert iqm(np.arange(8.0)) == pytest.approx(3.5)  # mean of 2, 3, 4, 5
    assert iqm(np.array([0.0, 1, 2, 100])) == pytest.approx(1.5)
    scores = np.random.default_rng(3).normal(size=(7, 5))
    assert iqm(scores) == pytest.approx(metrics.aggregate_iqm(scores))
    assert iqm(scores, axis=0) == pytest.approx(stats.trim_mean(scores, 0.25, axis=0))


def test_iqm_ci_is_seeded_and_leaves_the_global_rng_alone():
    scores = np.random.default_rng(0).normal(size=30)
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    first = iqm_ci(scores, reps=500, seed=7)
    assert np.array_equal(np.random.get_state()[1], before)
    assert iqm_ci(scores, reps=500, seed=7) == first
    assert iqm_ci(scores, reps=500, seed=8) != first
    value, low, high = first
    assert low < value < high


def test_intervals_do_not_depend_on_the_order_of_the_runs():
    scores = np.random.default_rng(1).normal(size=(7, 3))
    shuffled = np.random.default_rng(2).permutation(scores, axis=0)
    assert iqm_ci(shuffled, reps=300, seed=0) == iqm_ci(scores, reps=300, seed=0)
    curve, shuffled_curve = iqm_curve_ci(scores, reps=300), iqm_curve_ci(shuffled, reps=300)
    for bound, shuffled_bound in zip(curve, shuffled_curve, strict=True):
        assert np.array_equal(bound, shuffled_bound)


def test_iqm_ci_width_matches_the_trimmed_mean_standard_error():
    # The 25% trimmed mean of N(0, 1) has asymptotic variance ~1.19 / n (efficiency 0.84),
    # so a 95% interval of n = 200 runs is ~2 * 1.96 * sqrt(1.19 / 200) = 0.30 wide. The
    # bootstrap's estimate of that spread varies by ~1 / sqrt(2n) = 5% between samples;
    # +-25% leaves room for the asymptotics at this n.
    scores = np.random.default_rng(1).normal(size=200)
    _, low, high = iqm_ci(scores, reps=2000, seed=0)
    expected = 2 * 1.96 * np.sqrt(1.19 / 200)
    assert (high - low) == pytest.approx(expected, rel=0.25)


def test_one_run_gives_a_point_and_no_interval():
    value, low, high = iqm_ci(np.array([4.0]))
    assert value == 4.0 and np.isnan(low) and np.isnan(high)


def test_tasks_are_strata_of_the_bootstrap():
    scores = np.stack([np.zeros(10), np.full(10, 2.0)], axis=1)  # two tasks, constant each
    value, low, high = iqm_ci(scores, reps=200)
    # Resampling runs within each task cannot mix tasks, so the interval is a point.
    assert value == low == high == pytest.approx(1.0)


def test_curves_are_per_point_iqms():
    scores = np.random.default_rng(2).normal(size=(12, 5)) + np.arange(5)
    point, low, high = iqm_curve_ci(scores, reps=300)
    assert point == pytest.approx(iqm(scores, axis=0))
    assert point.shape == low.shape == high.shape == (5,)
    assert np.all(low <= point) and np.all(point <= high)
    with pytest.raises(ValueError, match="shape"):
        iqm_curve_ci(np.zeros(3))


def test_normalize_to_best():
    scores = np.array([[10.0, -5.0, 3.0, np.nan], [5.0, -1.0, 3.0, 2.0]])
    expected = np.array([[1.0, 0.0, 1.0, np.nan], [0.5, 1.0, 1.0, 1.0]])
    assert normalize_to_best(scores) == pytest.approx(expected, nan_ok=True)


def test_mean_and_standard_error():
    mean, se = mean_se(np.array([[1.0, 2.0, 3.0], [4.0, np.nan, np.nan]]), axis=1)
    assert mean == pytest.approx([2.0, 4.0])
    assert se == pytest.approx([1.0 / np.sqrt(3), 0.0])


def test_the_mean_of_a_method_that_never_ran_is_nan_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mean, se = mean_se(np.array([[np.nan, np.nan], [1.0, 3.0]]), axis=1)
    assert np.isnan(mean[0]) and se[0] == 0.0
    assert (mean[1], se[1]) == pytest.approx((2.0, 1.0))


def test_solve_rate_has_wilsons_interval():
    rate, low, high = solve_rate_ci(0, 3)
    assert (rate, low) == (0.0, 0.0)
    assert high == pytest.approx(1.96**2 / (3 + 1.96**2), abs=1e-3)  # Wilson's bound at 0 of n
    rate, low, high = solve_rate_ci(10, 10)
    assert (rate, high) == (1.0, 1.0)
    assert low == pytest.approx(10 / (10 + 1.96**2), abs=1e-3)
    rate, low, high = solve_rate_ci(7, 10)
    assert low < 0.7 < high
    with pytest.raises(ValueError, match="need 0 <= solved <= runs and runs > 0, got 4 of 3"):
        solve_rate_ci(4, 3)


def test_mcnemar_exact_counts_the_discordant_pairs_only():
    # results.md's physics checks: 4 discordant seeds to 0 give 0.125, 3 to 0 give 0.25.
    contacts = np.array([True, True, True, True])
    assert mcnemar_exact(contacts, ~contacts) == (4, 0, pytest.approx(0.125))
    hidden = np.array([False, False, False, True])
    assert mcnemar_exact(contacts, hidden) == (3, 0, pytest.approx(0.25))
    # Concordant pairs change nothing: 10 to 0 among 50 seeds is 2 * 0.5**10.
    first = np.r_[np.ones(10, bool), np.zeros(30, bool), np.ones(10, bool)]
    second = np.r_[np.zeros(40, bool), np.ones(10, bool)]
    assert mcnemar_exact(first, second) == (10, 0, pytest.approx(2 * 0.5**10))
    assert mcnemar_exact(first, first) == (0, 0, 1.0)
    with pytest.raises(ValueError, match="takes booleans"):
        mcnemar_exact(np.array([1, 0]), np.array([0, 1]))


def test_sign_test_drops_ties_and_is_the_two_sided_binomial():
    first = np.array([3.0, 2.0, 5.0, 1.0, 4.0, 4.0])
    second = np.array([1.0, 2.0, 4.0, 0.0, 6.0, 4.0])
    wins, losses, p = sign_test(first, second)
    assert (wins, losses) == (3, 1)
    assert p == pytest.approx(stats.binomtest(3, 4, 0.5).pvalue)
    assert p == pytest.approx(2 * (1 + 4) / 16)  # two-sided: P(X <= 1) + P(X >= 3) of Bin(4, 1/2)
    assert sign_test(first, first) == (0, 0, 1.0)
    with pytest.raises(ValueError, match="one shape"):
        sign_test(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="NaN"):
        sign_test(np.array([1.0, np.nan]), np.zeros(2))


def test_holm_on_a_known_family():
    p = np.array([0.01, 0.04, 0.03, 0.005])
    # Sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1: 0.02, 0.03, 0.06, 0.04 -> monotone 0.06.
    assert holm(p) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert holm(np.array([0.5, 0.9])) == pytest.approx([1.0, 1.0])  # capped at 1
    with_gap = holm(np.array([0.01, np.nan, 0.04]))
    assert np.isnan(with_gap[1]) and with_gap[[0, 2]] == pytest.approx([0.02, 0.04])
    assert holm(np.array([])).shape == (0,)


def test_holm_agrees_with_statsmodels():
    multitest = pytest.importorskip("statsmodels.stats.multitest")
    p = np.random.default_rng(4).uniform(0, 0.2, size=21)
    expected = multitest.multipletests(p, method="holm")[1]
    assert holm(p) == pytest.approx(expected)


def test_fisher_exact_is_scipys_two_sided_test():
    # The engines table of results.md: SB3's HalfBeta 6 of 6 against the jax engine's 10 of 50.
    assert fisher_exact(6, 6, 10, 50) == pytest.approx(0.00025, abs=5e-6)
    for counts in [(3, 8, 1, 4), (0, 4, 22, 50), (5, 5, 5, 5)]:
        a, n, b, m = counts
        expected = stats.fisher_exact([[a, n - a], [b, m - b]]).pvalue
        assert fisher_exact(*counts) == pytest.approx(expected)
    with pytest.raises(ValueError, match="got 5 of 4"):
        fisher_exact(5, 4, 0, 3)


def test_rank_sum_test_is_scipys_two_sided_mann_whitney():
    rng = np.random.default_rng(3)
    first, second = rng.normal(0, 1, 5), rng.normal(3, 1, 7)
    # Exact with no ties and a sample below 8: every one of first below every one of second.
    assert rank_sum_test(np.arange(5.0), np.arange(5.0, 12.0)) == pytest.approx(2 / 792)
    expected = stats.mannwhitneyu(first, second, alternative="two-sided").pvalue
    assert rank_sum_test(first, second) == pytest.approx(expected)
    assert rank_sum_test(second, first) == pytest.approx(expected)
    assert rank_sum_test(np.ones(4), np.ones(6)) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="without NaN"):
        rank_sum_test(np.array([1.0, np.nan]), np.ones(3))
    with pytest.raises(ValueError, match=r"shapes \(0,\) and \(3,\)"):
        rank_sum_test(np.array([]), np.ones(3))
