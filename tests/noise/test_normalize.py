"""The normalisers: the shipped polynomial and quantile map, the fitter and on-the-fly fits."""

import json
import math

import numpy as np
import pytest
from scipy import stats

from perlin_rl.noise.normalize import (
    PolyNormalizer,
    fit_normalizer,
    fit_poly,
    fit_quantile,
    get_normalizer,
    normal_moments,
    sample_line_marginal,
    write_shipped,
)

PI_FRAC = math.pi - 3

# 400000 samples along lines with step 0.618: neighbours are correlated, so take an
# effective size of 100000. Var of the sample variance ~ (kurtosis - 1) / n_eff with
# kurtosis <= 3: sd <= 0.0045, tolerance 0.03 (> 5 sd). KS: sd of the statistic is about
# 0.9 / sqrt(n_eff) = 0.003; the bound 0.01 is > 3 sd above the sampling noise.


@pytest.fixture(scope="module")
def fresh_samples():
    return sample_line_marginal(400_000, PI_FRAC, seed=1)


def test_normal_moments():
    assert np.array_equal(normal_moments(8), [0, 1, 0, 3, 0, 15, 0, 105])


def test_shipped_poly_gives_unit_variance_and_zero_mean(fresh_samples):
    poly = get_normalizer("poly", PI_FRAC)
    assert isinstance(poly, PolyNormalizer) and poly.degree == 1
    y = poly(fresh_samples)
    assert abs(y.mean()) < 0.02
    assert abs(y.var() - 1) < 0.03


def test_shipped_quantile_is_standard_normal(fresh_samples):
    quantile = get_normalizer("quantile", PI_FRAC)
    y = quantile(fresh_samples)
    assert stats.kstest(y, "norm").statistic < 0.01
    assert np.all(np.diff(quantile.x) > 0)
    assert np.allclose(quantile(-fresh_samples[:1000]), -y[:1000])


def test_poly_and_quantile_keep_the_dtype():
    x = np.linspace(-0.5, 0.5, 11, dtype=np.float32)
    for method in ("poly", "quantile"):
        assert get_normalizer(method, PI_FRAC)(x).dtype == np.float32


def test_fit_poly_degree_three_matches_four_moments():
    samples = sample_line_marginal(100_000, PI_FRAC, seed=2)
    poly = fit_poly(samples, degree=3, n_moments=4)
    y = poly(samples)
    # Two free odd coefficients could match variance and kurtosis exactly; E also holds the
    # odd moments, whose sample values (~1e-3) the fit trades off, so allow 1e-3.
    assert np.mean(y**2) == pytest.approx(1.0, abs=1e-3)
    assert np.mean(y**4) == pytest.approx(3.0, abs=1e-3)
    assert poly.coefficients[0] > 0 and poly.coefficients[1] > 0


def test_marginal_std_depends_on_the_offset():
    # The issue: std about 0.17 at offset 0 and about 0.25 at 0.5 (symmetric in the offset).
    std = {f: sample_line_marginal(100_000, f, seed=3).std() for f in (0.01, PI_FRAC, 0.5)}
    assert 0.15 < std[0.01] < std[PI_FRAC] < std[0.5] < 0.27
    mirrored = sample_line_marginal(100_000, 1 - PI_FRAC, seed=3).std()
    assert mirrored == pytest.approx(std[PI_FRAC], rel=0.03)


def test_other_offset_is_fitted_on_the_fly():
    poly = get_normalizer("poly", 0.5)
    assert poly is get_normalizer("poly", 0.5)
    y = poly(sample_line_marginal(200_000, 0.5, seed=4))
    assert abs(y.var() - 1) < 0.03
    assert poly.coefficients[0] < get_normalizer("poly", PI_FRAC).coefficients[0]


def test_fit_normalizer_reports_moments():
    fit = fit_normalizer(degree=1, n_moments=2, n_samples=50_000, seed=0)
    assert fit.moments[1] == pytest.approx(1.0, abs=1e-4)
    assert fit.monotone
    assert len(fit.moments) == 4
    text = fit.describe()
    assert "c1=" in text and "degree 1" in text


def test_write_shipped_round_trip(tmp_path):
    path = tmp_path / "normalizers.json"
    write_shipped(path, degree=3, n_moments=4, n_samples=50_000, seed=0)
    data = json.loads(path.read_text())
    assert data["y_frac"] == pytest.approx(PI_FRAC)
    assert data["poly"]["degree"] == 3 and len(data["poly"]["coefficients"]) == 2
    assert len(data["quantile"]["x"]) == len(data["quantile"]["z"])


def test_bad_input():
    samples = np.random.default_rng(0).uniform(-0.5, 0.5, 1000)
    for bad in (0, 2, -1, 1.0):
        with pytest.raises(ValueError, match="degree must be an odd integer"):
            fit_poly(samples, bad, 4)
    with pytest.raises(ValueError, match="moments must be an integer >= 2"):
        fit_poly(samples, 1, 1)
    with pytest.raises(ValueError, match="samples must be an integer >= 10000"):
        fit_normalizer(n_samples=10)
    with pytest.raises(ValueError, match="unknown normalize 'exact'"):
        get_normalizer("exact", PI_FRAC)
    with pytest.raises(ValueError, match="too few"):
        fit_quantile(np.zeros(100))
