"""coverage: the fraction of grid cells of the box that a trajectory visits."""

import numpy as np
import pytest

from perlin_rl.metrics import coverage


def test_counts_distinct_cells():
    positions = np.array([[0.1, 0.1], [0.2, 0.15], [0.9, 0.9], [0.6, 0.1]])
    assert coverage(positions, 0.0, 1.0, 2) == pytest.approx(3 / 4)
    assert coverage(positions, 0.0, 1.0, 10) == pytest.approx(4 / 100)


def test_box_edges_and_outside_points_count_in_border_cells():
    positions = np.array([[1.0, 1.0], [-5.0, 0.5], [0.0, 0.0]])
    assert coverage(positions, [0, 0], [1, 1], [2, 2]) == pytest.approx(3 / 4)


def test_per_axis_box_and_bins():
    positions = np.array([[-1.5, 10.0], [1.5, 10.0], [1.5, 29.0]])
    assert coverage(positions, [-2, 10], [2, 30], [4, 2]) == pytest.approx(3 / 8)


def test_dense_uniform_trajectory_covers_everything():
    positions = np.random.default_rng(0).uniform(-1, 1, (20_000, 2))
    assert coverage(positions, -1, 1, 10) == 1.0


def test_bad_input():
    with pytest.raises(ValueError, match=r"shape \(T, d\)"):
        coverage(np.zeros(5), 0, 1, 2)
    with pytest.raises(ValueError, match="finite"):
        coverage(np.array([[np.nan, 0.0]]), 0, 1, 2)
    with pytest.raises(ValueError, match="high must exceed low"):
        coverage(np.zeros((3, 2)), 1, 1, 2)
    for bad in (0, 2.5, [2, 0]):
        with pytest.raises(ValueError, match="bins must be a positive int"):
            coverage(np.zeros((3, 2)), 0, 1, bad)
