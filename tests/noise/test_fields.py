"""The Perlin fields: the paper's, and the `perlin-noise` package's checked against the package."""

import math

import numpy as np
import pytest
from perlin_noise import PerlinNoise

from perlin_rl.noise import make_noise
from perlin_rl.noise.fields import (
    check_field,
    fade_of,
    gradients_2d,
    lattice_keys_2d,
    quintic_fade,
)
from perlin_rl.noise.hashing import chain, seed_key
from perlin_rl.noise.lines import ROW_STRIDE, line_values
from perlin_rl.noise.normalize import PUBLISHED_DIVISOR
from perlin_rl.noise.perlin import smoothstep

from .helpers import run

K_SPEED, STEPS, PACKAGE_LINES = 0.33, 1024, 16


def test_quintic_fade_is_a_c2_blend():
    t = np.linspace(0, 1, 101)
    f = quintic_fade(t)
    assert f[0] == 0 and f[-1] == 1
    np.testing.assert_allclose(f + f[::-1], 1, atol=1e-12)  # f(1 - t) = 1 - f(t)
    slope = np.gradient(f, t)
    assert abs(slope[0]) < 1e-3 and abs(slope[-1]) < 1e-3
    assert fade_of("perlin-noise") is quintic_fade and fade_of("paper") is smoothstep


def test_gradient_laws():
    key = chain(seed_key(7), np.arange(200_000))
    paper = gradients_2d(key, "paper", np.float64)
    np.testing.assert_allclose(np.linalg.norm(paper, axis=-1), 1, atol=1e-12)
    package = gradients_2d(key, "perlin-noise", np.float64)
    assert package.min() >= -1 and package.max() < 1
    # Uniform on [-1, 1): mean 0 (sd 0.0013 at 2e5 draws), variance 1/3 (sd 0.0007),
    # and the two components independent (correlation sd 0.0022).
    assert np.all(np.abs(package.mean(axis=0)) < 0.007)
    np.testing.assert_allclose(package.var(axis=0), 1 / 3, atol=0.004)
    assert abs(np.corrcoef(package.T)[0, 1]) < 0.011


def test_unknown_field_names_the_fields():
    with pytest.raises(
        ValueError, match="unknown field 'noise'; choose one of: paper, perlin-noise"
    ):
        check_field("noise")
    with pytest.raises(ValueError, match="unknown field"):
        make_noise("perlin", 2, field="package")


def test_package_lattice_index_repeats_gradients_as_the_package_does():
    seeds = np.array([5], dtype=np.uint64)
    columns, rows = np.arange(40)[None, :], np.arange(4)
    paper = lattice_keys_2d(seeds, columns, rows, "paper")[0]
    package = lattice_keys_2d(seeds, columns, rows, "perlin-noise")[0]
    # Row r + 1 at column x is row r at column x + 10 (both hash to x + 10 r + 11).
    np.testing.assert_array_equal(package[:-10, 1:], package[10:, :-1])
    assert len(np.unique(paper)) == paper.size
    # So dimension 1 of a line is dimension 0 twenty columns (here 80 steps) later.
    proc = make_noise("perlin", (2, 2), seed=1, k_speed=0.25, field="perlin-noise")
    x = run(proc, 300)
    np.testing.assert_array_equal(x[:-80, :, 1], x[80:, :, 0])


@pytest.mark.parametrize("kind", ["perlin", "harmonic_perlin", "dirty_perlin"])
def test_shared_lines_put_every_env_on_lines_of_one_field(kind):
    # As the published code: env e, dimension i reads line e * n_dims + i of one field.
    shared = make_noise(kind, (3, 2), seed=2, restart="never", lines="shared")
    single = make_noise(kind, (1, 6), seed=2, restart="never")
    if kind != "dirty_perlin":  # dirty's white part stays per env
        np.testing.assert_array_equal(run(shared, 50).reshape(50, 6), run(single, 50)[:, 0])
    # On the package field env 1 is then env 0 twenty columns (80 steps at 0.25) later.
    proc = make_noise(
        "perlin",
        (2, 1),
        seed=3,
        k_speed=0.25,
        field="perlin-noise",
        restart="never",
        lines="shared",
    )
    x = run(proc, 300)
    np.testing.assert_array_equal(x[:-80, 1], x[80:, 0])


def test_shared_lines_need_restart_never():
    with pytest.raises(ValueError, match="lines='shared' needs restart='never'"):
        make_noise("perlin", (2, 1), lines="shared")
    with pytest.raises(ValueError, match="unknown lines 'all'; choose one of: per_env, shared"):
        make_noise("perlin", (2, 1), lines="all")


def test_package_field_lines_are_the_four_corner_sum():
    # The line code equals the package's formula, sum over corners of
    # fade(1 - |dx|) fade(1 - |dy|) (g . d), evaluated point by point with the same gradients.
    seeds = np.array([3, 11], dtype=np.uint64)
    y_frac, n_dims = math.pi - 3, 2
    values = line_values(seeds, np.array([0, 5]), 40, K_SPEED, y_frac, n_dims, "perlin-noise")
    for env, (seed, start) in enumerate(zip(seeds, (0, 5), strict=True)):
        for dim in range(n_dims):
            for row, t in enumerate(range(start, start + 40)):
                x, y = t * K_SPEED, ROW_STRIDE * dim + y_frac
                total = 0.0
                for cx in (math.floor(x), math.floor(x) + 1):
                    for cy in (math.floor(y), math.floor(y) + 1):
                        # The package's lattice index of (cx, cy), with our hash.
                        key = chain(seed_key(np.array([seed])), np.array([cx + 10 * cy + 1]))
                        g = gradients_2d(key, "perlin-noise", np.float64)[0]
                        w = quintic_fade(1 - abs(x - cx)) * quintic_fade(1 - abs(y - cy))
                        total += w * (g[0] * (x - cx) + g[1] * (y - cy))
                assert abs(values[row, env, dim] - total) < 1e-5


@pytest.fixture(scope="module")
def package_lines() -> np.ndarray:
    """The published code's noise: the package on the line y = pi, divided by pi/20."""
    rows = [
        [PerlinNoise(seed=1000 + s)([t * K_SPEED, math.pi]) for t in range(1, STEPS + 1)]
        for s in range(PACKAGE_LINES)
    ]
    return np.array(rows).T / PUBLISHED_DIVISOR


def _our_lines(field: str) -> np.ndarray:
    proc = make_noise("perlin", (64, 1), seed=0, k_speed=K_SPEED, field=field, normalize="constant")
    return run(proc, STEPS)[:, :, 0].astype(np.float64)


def _line_statistics(x: np.ndarray) -> dict[str, np.ndarray]:
    """Per-line statistics of (steps, lines): each is one independent value per line."""
    freqs = np.fft.rfftfreq(x.shape[0])
    power = np.abs(np.fft.rfft(x - x.mean(axis=0), axis=0)) ** 2 / x.shape[0]
    stats = {"variance": x.var(axis=0), "lag-1": np.mean(x[1:] * x[:-1], axis=0) / x.var(axis=0)}
    for low, high in ((0.0, 0.05), (0.05, 0.2), (0.2, 0.51)):
        band = (freqs >= low) & (freqs < high)
        stats[f"power {low}-{high}"] = power[band].mean(axis=0)
    for n in (10, 30, 100):
        sums = x[: x.shape[0] // n * n].reshape(-1, n, x.shape[1]).sum(axis=1)
        stats[f"var of {n}-step sums"] = np.mean(sums**2, axis=0)
    return stats


def _z_scores(ours: np.ndarray, package: np.ndarray) -> dict[str, float]:
    # A statistic's mean over independent lines has standard error sd / sqrt(lines); the
    # difference of the two means is compared with its own standard error.
    a, b = _line_statistics(ours), _line_statistics(package)
    return {
        name: (a[name].mean() - b[name].mean())
        / math.sqrt(a[name].var(ddof=1) / a[name].size + b[name].var(ddof=1) / b[name].size)
        for name in a
    }


def test_package_field_matches_the_package(package_lines):
    # 16 package lines and 64 of ours, 1024 steps each. Every statistic is within 4 standard
    # errors of the package's (a false alarm has probability < 1e-3 over the 8 statistics).
    # The 100-step sums see the package's repeated gradients 10 columns (30 steps) apart.
    z = _z_scores(_our_lines("perlin-noise"), package_lines)
    assert all(abs(value) < 4 for value in z.values()), z


def test_paper_field_is_told_apart_from_the_package(package_lines):
    # The same test has the power to see the difference the issue names: the paper's field
    # (smoothstep, unit gradients) has lag-1 0.56 against 0.50 and variance 1.40 against 0.97
    # under the constant normaliser.
    z = _z_scores(_our_lines("paper"), package_lines)
    assert z["lag-1"] > 8 and z["variance"] > 8 and z["var of 10-step sums"] > 8
