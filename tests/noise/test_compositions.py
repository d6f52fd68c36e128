"""Harmonic and dirty Perlin: unit variance, the octave and ratio knobs, bad input."""

import numpy as np
import pytest

from perlin_rl.metrics import mean_squared_jerk
from perlin_rl.noise import make_noise
from perlin_rl.noise.compositions import hashed_normal

from .helpers import lag1, run


@pytest.mark.parametrize(
    ("kind", "params"),
    [
        ("harmonic_perlin", {"octaves": 4}),
        ("dirty_perlin", {"dirty_ratio": 1 / 3}),
    ],
)
def test_pooled_mean_zero_std_one(kind, params):
    # 64 streams x 2000 steps, n_eff >= 18000 as for plain Perlin (the faster octaves and the
    # white part only decorrelate more): tolerances > 5 sd, as in test_perlin_process.
    x = run(make_noise(kind, (16, 4), seed=0, **params), 2000)
    assert abs(x.mean()) < 0.04
    assert abs(x.std() - 1) < 0.03


def test_one_octave_is_plain_perlin():
    harmonic = run(make_noise("harmonic_perlin", (3, 2), seed=5, octaves=1), 300)
    plain = run(make_noise("perlin", (3, 2), seed=5), 300)
    assert np.array_equal(harmonic, plain)


def test_more_octaves_are_less_smooth():
    msj = [
        mean_squared_jerk(
            run(make_noise("harmonic_perlin", (8, 4), seed=1, octaves=o, k_speed=0.05), 800)
        )
        for o in (1, 2, 4)
    ]
    assert msj[0] < msj[1] < msj[2]


def test_dirty_ratio_moves_from_perlin_to_white():
    rho = [
        lag1(run(make_noise("dirty_perlin", (8, 4), seed=2, dirty_ratio=f, k_speed=0.05), 1000))
        for f in (0.0, 0.5, 1.0)
    ]
    assert rho[0] > 0.98
    assert rho[0] > rho[1] > rho[2]
    # Pure white part: 32000 pairs, sd of the lag-1 correlation 1/sqrt(32000) = 0.0056.
    assert abs(rho[2]) < 0.03


def test_hashed_normal_is_iid_standard_normal():
    # 40000 values per stream set; sd of the mean 0.005, of the std 0.0035 (5 sd bounds).
    x = hashed_normal(np.array([1, 2], dtype=np.uint64), np.array([0, 7]), 2000, 10)
    assert x.shape == (2000, 2, 10)
    assert abs(x.mean()) < 0.025
    assert abs(x.std() - 1) < 0.018
    assert abs(lag1(x)) < 0.025
    again = hashed_normal(np.array([2], dtype=np.uint64), np.array([9]), 5, 10)
    assert np.array_equal(again[:, 0], x[2:7, 1])


def test_bad_parameters():
    for bad in (0, -1, 1.5, "3"):
        with pytest.raises(ValueError, match="octaves must be an integer >= 1"):
            make_noise("harmonic_perlin", 3, octaves=bad)
    for bad in (-0.1, 1.5, "half", None):
        with pytest.raises(ValueError, match=r"dirty_ratio must be a number in \[0, 1\]"):
            make_noise("dirty_perlin", 3, dirty_ratio=bad)
    with pytest.raises(ValueError, match="k_speed must be"):
        make_noise("harmonic_perlin", 3, k_speed=0)
    with pytest.raises(ValueError, match=r"k_speed \* 2\^2 \(octave 2\) must not be an integer"):
        make_noise("harmonic_perlin", 3, octaves=3, k_speed=0.25)
    with pytest.raises(ValueError, match="k_speed must be"):
        make_noise("dirty_perlin", 3, k_speed=-1)
