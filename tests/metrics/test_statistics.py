import numpy as np
import pytest
from rliable import metrics
from scipy import stats

from perlin_rl.metrics.statistics import (
    iqm,
    iqm_ci,
    iqm_curve_ci,
    mean_se,
    normalize_to_best,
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
