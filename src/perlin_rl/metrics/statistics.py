"""Aggregate statistics of RL results as the paper reports them, built on rliable.

IQM with stratified-bootstrap confidence intervals, scores normalised to the best noise, mean
with standard error, and the tests that compare noises (the exact sign test and McNemar's on
runs paired by seed, Fisher's exact test and the rank-sum test on unpaired ones, Holm's
correction); pure functions of numpy arrays of shape (runs, ...).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
from rliable import library as rly

# rliable's bootstrap needs two runs to resample anything; with one the CI is undefined.
MIN_RUNS_FOR_CI = 2


@contextmanager
def _global_numpy_seed(seed: int) -> Iterator[None]:
    # rliable's StratifiedBootstrap draws its indices from numpy's global RNG (its
    # random_state argument does not reach them), so a fixed seed needs the global state,
    # which is restored afterwards so that callers' randomness is untouched.
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


def iqm(scores: np.ndarray, axis: int | None = None) -> np.ndarray:
    """Interquartile mean: the mean of the middle 50% (25% trimmed from each end).

    :param scores: any array
    :param axis: the axis to aggregate, None = all values
    :return: the IQM (a scalar array for axis=None)
    """
    values = np.asarray(scores, dtype=float)
    if axis is None:
        values, axis = values.reshape(-1), 0
    values = np.moveaxis(values, axis, 0)
    # As scipy.stats.trim_mean (rliable's IQM) cuts: int(0.25 * n) from each end, but on a
    # sort rather than a partition per call, which keeps bootstrap loops fast.
    n = values.shape[0]
    cut = int(0.25 * n)
    return np.asarray(np.mean(np.sort(values, axis=0)[cut : n - cut], axis=0))


def _bootstrap(
    scores: np.ndarray, func, reps: int, confidence: float, seed: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # Runs sorted per column: an interval depends on the scores, not on the order the runs
    # came in (the statistics here are per column, so the sort changes no point estimate).
    scores = np.sort(scores, axis=0)
    point = np.asarray(func(scores), dtype=float)
    if scores.shape[0] < MIN_RUNS_FOR_CI:
        nan = np.full_like(point, np.nan)
        return point, nan, nan.copy()
    with _global_numpy_seed(seed), warnings.catch_warnings():
        # arch warns about rliable's use of its deprecated random_state argument.
        warnings.simplefilter("ignore", FutureWarning)
        _, intervals = rly.get_interval_estimates(
            {"scores": scores},
            func,
            reps=reps,
            confidence_interval_size=confidence,
        )
    low, high = np.asarray(intervals["scores"], dtype=float)
    return point, low, high


def iqm_ci(
    scores: np.ndarray, reps: int = 2000, confidence: float = 0.95, seed: int = 0
) -> tuple[float, float, float]:
    """IQM over runs and tasks and its stratified-bootstrap (percentile) confidence interval.

    :param scores: shape (runs,) for one task or (runs, tasks); the bootstrap resamples runs
        within each task
    :param reps: bootstrap replications
    :param confidence: coverage of the interval
    :param seed: seed of the bootstrap (same seed -> same interval)
    :return: (IQM, lower, upper); lower and upper are NaN with fewer than 2 runs
    """
    scores = _as_runs_by_tasks(scores)
    point, low, high = _bootstrap(scores, lambda s: np.array([iqm(s)]), reps, confidence, seed)
    return float(point[0]), float(low[0]), float(high[0])


def iqm_curve_ci(
    scores: np.ndarray, reps: int = 2000, confidence: float = 0.95, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IQM over runs at each point of a learning curve, with its bootstrap interval.

    As rliable's sample-efficiency curves, runs are resampled independently at each point.

    :param scores: shape (runs, points)
    :param reps: bootstrap replications
    :param confidence: coverage of the interval
    :param seed: seed of the bootstrap
    :return: (IQM, lower, upper), each of shape (points,); bounds NaN with fewer than 2 runs
    """
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 2:
        raise ValueError(f"scores must have shape (runs, points), got {scores.shape}")
    return _bootstrap(scores[:, None, :], lambda s: iqm(s[:, 0, :], axis=0), reps, confidence, seed)


def normalize_to_best(scores: np.ndarray) -> np.ndarray:
    """Normalise each task's scores of several methods to its best method (figures 8, 9, 20).

    A task's scores map linearly so that its best method scores 1 and 0 stays 0 when every
    score is >= 0 (score / best, the paper's normalisation); a task with negative scores is
    anchored at its worst method instead (which then scores 0), since score / best would flip
    signs. A task whose methods all score the same gets 1 for every method.

    :param scores: shape (methods, tasks), e.g. the IQM final return of each noise per env
    :return: the normalised scores, same shape
    """
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 2:
        raise ValueError(f"scores must have shape (methods, tasks), got {scores.shape}")
    best = np.nanmax(scores, axis=0)
    floor = np.minimum(np.nanmin(scores, axis=0), 0.0)
    span = best - floor
    flat = span <= 0
    normalised = (scores - floor) / np.where(flat, 1.0, span)
    return np.where(flat, 1.0, normalised)


def mean_se(values: np.ndarray, axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error of the mean (ddof=1) along an axis, ignoring NaNs.

    :param values: any array
    :param axis: the axis to aggregate
    :return: (mean, SE); SE is 0 where at most one value is present, the mean NaN where none is
    """
    values = np.asarray(values, dtype=float)
    count = np.sum(~np.isnan(values), axis=axis)
    with warnings.catch_warnings():
        # All-NaN slices (a method that ran on no task) give NaN, without numpy's warning.
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(values, axis=axis)
        std = np.nanstd(values, axis=axis, ddof=1)
    se = np.where(count > 1, std / np.sqrt(np.maximum(count, 1)), 0.0)
    return mean, se


def solve_rate_ci(solved: int, runs: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """Return the fraction of runs that solved a task, with its Wilson score interval.

    Wilson's interval, not the bootstrap: with a handful of runs and all or none solved, a
    bootstrap interval collapses to a point, Wilson's does not.

    :param solved: the number of runs that solved it
    :param runs: the number of runs (> 0)
    :param confidence: the confidence level of the interval
    :return: (rate, low, high)
    """
    from scipy.stats import binomtest

    if runs <= 0 or not 0 <= solved <= runs:
        raise ValueError(f"need 0 <= solved <= runs and runs > 0, got {solved} of {runs}")
    interval = binomtest(solved, runs).proportion_ci(confidence, method="wilson")
    return solved / runs, float(interval.low), float(interval.high)


def sign_test(first: np.ndarray, second: np.ndarray) -> tuple[int, int, float]:
    """Test paired scores with the exact two-sided sign test (ties dropped).

    The pairs where the two differ are a binomial sample at 1/2 under the null hypothesis that
    neither tends to be the larger.

    :param first: shape (pairs,), e.g. one noise's final return per seed
    :param second: shape (pairs,), the other noise's on the same seeds
    :return: (pairs where first is larger, pairs where second is larger, exact p); p is 1.0
        when no pair differs
    """
    from scipy.stats import binomtest

    first, second = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    if first.ndim != 1 or first.shape != second.shape:
        raise ValueError(
            f"need two arrays of paired scores of one shape (pairs,), got {first.shape} "
            f"and {second.shape}"
        )
    if np.isnan(first).any() or np.isnan(second).any():
        raise ValueError("paired scores must not be NaN; drop the pairs that lack a score")
    wins, losses = int(np.sum(first > second)), int(np.sum(first < second))
    if wins + losses == 0:
        return 0, 0, 1.0
    return wins, losses, float(binomtest(wins, wins + losses, 0.5).pvalue)


def mcnemar_exact(first: np.ndarray, second: np.ndarray) -> tuple[int, int, float]:
    """McNemar's exact test of paired successes: the sign test on the discordant pairs.

    :param first: shape (pairs,), booleans: did the run succeed (e.g. per seed)
    :param second: shape (pairs,), booleans of the other arm on the same seeds
    :return: (pairs where only first succeeded, pairs where only second did, exact two-sided
        p); 4 to 0 gives 0.125, 3 to 0 0.25
    """
    first, second = np.asarray(first), np.asarray(second)
    for values in (first, second):
        if values.dtype != np.bool_:
            raise ValueError(f"McNemar's test takes booleans (success per run), got {values.dtype}")
    return sign_test(first.astype(float), second.astype(float))


def holm(p_values: np.ndarray) -> np.ndarray:
    """Holm's step-down adjustment of a family of p-values (family-wise error control).

    The i-th smallest of m p-values is multiplied by m - i + 1 (i from 1), then made
    non-decreasing in that order and capped at 1; a test stands at level alpha where its
    adjusted p is below alpha. NaN entries are not tests: they stay NaN and do not count in m.

    :param p_values: shape (tests,)
    :return: the adjusted p-values, same shape and order
    """
    p_values = np.asarray(p_values, dtype=float)
    if p_values.ndim != 1:
        raise ValueError(f"p_values must have shape (tests,), got {p_values.shape}")
    adjusted = np.full_like(p_values, np.nan)
    tested = np.flatnonzero(~np.isnan(p_values))
    order = tested[np.argsort(p_values[tested], kind="stable")]
    factors = len(order) - np.arange(len(order))
    adjusted[order] = np.minimum(np.maximum.accumulate(p_values[order] * factors), 1.0)
    return adjusted


def fisher_exact(successes: int, runs: int, other_successes: int, other_runs: int) -> float:
    """Fisher's exact two-sided test of two success rates of unpaired runs.

    :param successes: successes of the first group
    :param runs: runs of the first group (> 0)
    :param other_successes: successes of the second group
    :param other_runs: runs of the second group (> 0)
    :return: the two-sided p-value of scipy's `fisher_exact` on the 2 x 2 table
    """
    from scipy.stats import fisher_exact as scipy_fisher_exact

    for solved, total in ((successes, runs), (other_successes, other_runs)):
        if total <= 0 or not 0 <= solved <= total:
            raise ValueError(f"need 0 <= successes <= runs and runs > 0, got {solved} of {total}")
    table = [[successes, runs - successes], [other_successes, other_runs - other_successes]]
    return float(scipy_fisher_exact(table).pvalue)


def rank_sum_test(first: np.ndarray, second: np.ndarray) -> float:
    """Test two unpaired samples of scores with the two-sided Wilcoxon-Mann-Whitney test.

    The null hypothesis: a score of either sample is as likely to be the larger. scipy's
    `mannwhitneyu` with its default method: exact where a sample has fewer than 8 scores and
    there are no ties, else the normal approximation with the tie and continuity corrections.

    :param first: shape (runs,), e.g. one engine's final returns of an arm
    :param second: shape (other runs,), the other engine's of the same arm
    :return: the two-sided p-value
    """
    from scipy.stats import mannwhitneyu

    first, second = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    for values in (first, second):
        if values.ndim != 1 or values.size == 0 or np.isnan(values).any():
            raise ValueError(
                f"need two non-empty arrays of scores of shape (runs,) without NaN, got "
                f"shapes {first.shape} and {second.shape}"
            )
    return float(mannwhitneyu(first, second, alternative="two-sided").pvalue)


def _as_runs_by_tasks(scores: np.ndarray) -> np.ndarray:
    scores = np.asarray(scores, dtype=float)
    if scores.ndim == 1:
        scores = scores[:, None]
    if scores.ndim != 2 or scores.shape[0] == 0:
        raise ValueError(f"scores must have shape (runs,) or (runs, tasks), got {scores.shape}")
    return scores
