"""Ornstein-Uhlenbeck noise: stationary N(0, 1) from the first step, lag-1 correlation a."""

import math

import numpy as np
import pytest

from perlin_rl.noise import make_noise

from .helpers import lag1


def test_stationary_unit_variance_and_lag1():
    proc = make_noise("ou", (64, 4), seed=0, theta=1.0, dt=0.5)
    x = np.stack([proc.sample() for _ in range(500)]).astype(np.float64)
    a = math.exp(-0.5)
    # 256 AR(1) streams of 500 steps: n_eff = 128000 (1 - a) / (1 + a) = 31000, so the mean
    # has sd 0.0057 and the variance sd sqrt(2 / 31000) = 0.008; lag-1 estimate sd
    # sqrt((1 - a^2) / 128000) = 0.0022. All bounds are >= 5 sd.
    assert abs(x.mean()) < 0.03
    assert abs(x.var() - 1) < 0.04
    assert abs(lag1(x) - a) < 0.011
    # Started from the stationary law: the first step alone is N(0, 1) over 256 streams
    # (sd of the variance sqrt(2 / 256) = 0.088).
    assert abs(x[0].var() - 1) < 0.44


def test_reset_redraws_from_the_stationary_law():
    proc = make_noise("ou", (2000,), seed=1)
    proc.reset()
    first = proc.sample()
    single = make_noise("ou", 5, seed=1)
    single.reset([0])
    assert single.sample().shape == (5,)
    # 2000 draws of N(0, 1): sd of the variance 0.032.
    assert abs(first.var() - 1) < 0.16


def test_bad_parameters():
    for name in ("theta", "dt"):
        for bad in (0, -1.0, math.nan):
            with pytest.raises(ValueError, match=f"{name} must be"):
                make_noise("ou", 3, **{name: bad})
