"""Perlin noise of any dimension: lattice zeros, bound, C1 continuity, determinism, seeds."""

import warnings

import numpy as np
import pytest

from perlin_rl.noise import perlin
from perlin_rl.noise.perlin import MAX_COORDINATE, lattice_gradients

DIMS = [1, 2, 3, 4]


def random_points(n, count=20_000, spread=1000.0, seed=0):
    return np.random.default_rng(seed).uniform(-spread, spread, (count, n))


@pytest.mark.parametrize("n", DIMS)
def test_zero_at_lattice_points(n):
    lattice = np.round(random_points(n, 2000))
    assert np.all(np.abs(perlin(lattice, seed=3)) < 1e-12)


@pytest.mark.parametrize("n", DIMS)
def test_bounded_by_half_sqrt_n_and_not_degenerate(n):
    values = perlin(random_points(n), seed=1)
    assert np.max(np.abs(values)) <= np.sqrt(n) / 2 + 1e-12
    assert values.std() > 0.1


@pytest.mark.parametrize("n", DIMS)
def test_c1_across_cell_faces(n):
    # Points on a face x_k = integer; one-sided differences of step h. For a C1 field the two
    # one-sided slopes agree up to O(h) (the second derivative is bounded); a kink would leave
    # an O(1) gap, and a jump an O(1/h) one.
    h = 1e-6
    rng = np.random.default_rng(2)
    points = rng.uniform(-20, 20, (2000, n))
    axis = rng.integers(0, n, 2000)
    rows = np.arange(2000)
    points[rows, axis] = np.round(points[rows, axis])
    step = np.zeros_like(points)
    step[rows, axis] = h
    centre, up, down = perlin(points, 5), perlin(points + step, 5), perlin(points - step, 5)
    assert np.max(np.abs(up - down)) < 1e-5
    right, left = (up - centre) / h, (centre - down) / h
    assert np.max(np.abs(right - left)) < 1e-3
    assert np.max(np.abs(right)) > 0.1


@pytest.mark.parametrize("n", DIMS)
def test_deterministic_and_shape_preserving(n):
    points = random_points(n, 60).reshape(3, 4, 5, n)
    values = perlin(points, seed=7)
    assert values.shape == (3, 4, 5)
    assert values.dtype == np.float64
    assert np.array_equal(values, perlin(points, seed=7))
    assert np.array_equal(values.ravel(), perlin(points.reshape(-1, n), seed=7))


@pytest.mark.parametrize("n", DIMS)
def test_seeds_and_neighbouring_cells_are_independent(n):
    # 20000 points spread over (2e6)^n cells share essentially no cell, so the values are
    # independent draws: a sample correlation has sd 1/sqrt(20000) = 0.0071; 0.035 is 5 sd.
    points = random_points(n, spread=1e6)
    fields = np.stack([perlin(points, seed=s) for s in (0, 1, 2, 2**40, -1)])
    corr = np.corrcoef(fields)
    off_diagonal = corr[~np.eye(len(fields), dtype=bool)]
    assert np.max(np.abs(off_diagonal)) < 0.035
    # The hash must also decorrelate nearby lattice points of one seed: a shift by two cells
    # shares no corner (a shift by one shares a face, hence real correlation).
    shifted = perlin(points + 2 * np.eye(n)[-1], seed=0)
    assert abs(np.corrcoef(fields[0], shifted)[0, 1]) < 0.035
    # Symmetric about 0 (appendix D.1): mean sd <= 0.5 / sqrt(20000) = 0.0035; 5 sd.
    assert abs(fields.mean()) < 0.018


@pytest.mark.parametrize("n", [2, 3, 5])
def test_gradients_are_uniform_unit_vectors(n):
    # For g uniform on the sphere E[g] = 0 and E[g g^T] = I / n; each entry is a mean of
    # 40000 terms bounded by 1, so its sd is < 1 / sqrt(40000) = 0.005; 0.025 is 5 sd.
    lattice = np.stack(np.unravel_index(np.arange(40_000), (200,) * 2), axis=-1)
    lattice = np.concatenate([lattice, np.zeros((40_000, n - 2), dtype=int)], axis=-1)
    g = lattice_gradients(lattice.astype(np.int64), seed=11)
    assert np.allclose(np.linalg.norm(g, axis=-1), 1.0)
    assert np.max(np.abs(g.mean(axis=0))) < 0.025
    assert np.max(np.abs(g.T @ g / len(g) - np.eye(n) / n)) < 0.025


def test_one_dimensional_gradients_are_signs():
    g = lattice_gradients(np.arange(10_000, dtype=np.int64)[:, None], seed=0)
    assert set(np.unique(g)) == {-1.0, 1.0}
    # Fair coin: sd of the mean is 0.01; 0.05 is 5 sd.
    assert abs(g.mean()) < 0.05


def test_bad_input():
    with pytest.raises(ValueError, match="shape"):
        perlin(np.float64(0.5))
    with pytest.raises(ValueError, match="shape"):
        perlin(np.zeros((3, 0)))
    with pytest.raises(ValueError, match="finite"):
        perlin(np.array([[0.5, np.nan]]))
    with pytest.raises(ValueError, match="seed must be an integer"):
        perlin(np.zeros((1, 2)), seed=0.5)


def test_coordinates_out_of_range_are_refused_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for bad in (1e20, -1e20, MAX_COORDINATE):
            with pytest.raises(ValueError, match="magnitude below 2\\^52"):
                perlin(np.array([[bad, 0.5]]))
        edge = np.array([[MAX_COORDINATE - 0.5, 0.5]])
        assert np.isfinite(perlin(edge)).all()
