"""The sampling-line engine equals 2-D Perlin noise on the lines, and its offsets are checked."""

import math

import numpy as np
import pytest

from perlin_rl.noise import perlin
from perlin_rl.noise.lines import ROW_STRIDE, line_fraction, line_points, line_values


@pytest.mark.parametrize("k_speed", [0.33, 0.05, 1.7])
def test_line_values_equal_perlin_on_the_lines(k_speed):
    seeds = np.array([0, 2**63 + 5, 77], dtype=np.uint64)
    start = np.array([0, 1000, 13], dtype=np.int64)
    values = line_values(seeds, start, 120, k_speed, 0.3, 5)
    assert values.shape == (120, 3, 5)
    assert values.dtype == np.float32
    for env in range(3):
        steps = start[env] + np.arange(120)
        expected = perlin(line_points(steps, k_speed, 0.3, 5), seed=int(seeds[env]))
        # float32 arithmetic on values of size <= 0.71: rounding well below 1e-5.
        assert np.max(np.abs(values[:, env] - expected)) < 1e-5


def test_lines_use_distinct_lattice_rows_with_one_fraction():
    points = line_points(np.arange(3), 0.5, 0.25, 4)
    y = points[0, :, 1]
    assert np.allclose(y - np.floor(y), 0.25)
    assert np.array_equal(np.floor(y), ROW_STRIDE * np.arange(4))
    assert ROW_STRIDE >= 2


def test_line_fraction():
    assert line_fraction(math.pi) == pytest.approx(math.pi - 3)
    assert line_fraction(-0.25) == pytest.approx(0.75)
    assert line_fraction(np.float32(0.5)) == 0.5
    for bad in (3, 0.0, -2.0):
        with pytest.raises(ValueError, match="must not be an integer"):
            line_fraction(bad)
    for bad in (math.nan, math.inf, "pi", None):
        with pytest.raises(ValueError, match="finite number"):
            line_fraction(bad)
