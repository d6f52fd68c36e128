"""Helpers shared by the noise tests: drawing a run of steps and its lag-1 autocorrelation."""

import numpy as np


def run(proc, n):
    """Return `n` consecutive samples of `proc`, stacked on a new time axis 0."""
    return np.stack([proc.sample().copy() for _ in range(n)])


def lag1(x):
    """Return the lag-1 autocorrelation of `x` along axis 0, pooled over the other axes."""
    return np.corrcoef(x[1:].ravel(), x[:-1].ravel())[0, 1]
