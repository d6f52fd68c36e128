"""The Normalize map of the Perlin process: Perlin samples on a sampling line -> N(0, 1).

The paper's odd polynomial fitted on moments (section 3.2), the exact quantile map
Phi^-1(F(x)) (appendix D.3), and the published code's constant; fits in `data/normalizers.json`.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from pathlib import Path

import numpy as np

from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.fields import PAPER_FIELD
from perlin_rl.noise.lines import line_fraction, line_values

NORMALIZE_METHODS = ("poly", "quantile", "constant")
# The published code divides every raw value by pi/20 (its `normal_factor`), whatever the
# field or offset: std 0.98 on the package's field at offset frac(pi), 1.18 on the paper's.
PUBLISHED_DIVISOR = math.pi / 20
SHIPPED_PATH = Path(__file__).with_name("data") / "normalizers.json"
# The shipped polynomial: first order (the paper's), fitted on the first two moments, which
# gives exact unit variance; `perlin-rl fit-normalizer` defaults to the same settings.
SHIPPED_DEGREE = 1
SHIPPED_MOMENTS = 2
SHIPPED_SAMPLES = 4_000_000
# Fits for offsets other than the shipped one are made on first use with these settings.
ON_THE_FLY_SAMPLES = 1_000_000
# An irrational step along x visits the cell positions uniformly, as a long rollout does.
_FIT_SPEED = (math.sqrt(5.0) - 1.0) / 2.0
_FIT_DIMS = 16
_QUANTILE_Z = np.linspace(-4.0, 4.0, 401)


def normal_moments(k: int) -> np.ndarray:
    """Return the raw moments E[Z^m], m = 1..k, of Z ~ N(0, 1): 0 for odd m, (m-1)!! for even.

    :param k: the number of moments
    :return: float64 array (k,)
    """
    return np.array(
        [0.0 if m % 2 else math.prod(range(m - 1, 0, -2)) for m in range(1, k + 1)], float
    )


def sample_line_marginal(
    n_samples: int, y_frac: float, seed: int = 0, field: str = PAPER_FIELD
) -> np.ndarray:
    """Draw raw Perlin samples along sampling lines with offset `y_frac`, as the process does.

    :param n_samples: the number of samples (rounded up to a whole block)
    :param y_frac: the fractional offset of the lines
    :param seed: seed of the per-line Perlin seeds
    :param field: the Perlin field, one of `perlin_rl.noise.fields.FIELDS`
    :return: float64 array (n_samples,)
    """
    n_lines = 64
    n_steps = -(-n_samples // (n_lines * _FIT_DIMS))
    seeds = np.random.default_rng(seed).integers(0, 2**63, size=n_lines).astype(np.uint64)
    start = np.zeros(n_lines, np.int64)
    values = line_values(seeds, start, n_steps, _FIT_SPEED, y_frac, _FIT_DIMS, field)
    return values.astype(np.float64).ravel()[:n_samples]


def raw_moments(y: np.ndarray, k: int) -> np.ndarray:
    """Return the empirical raw moments mean(y^m), m = 1..k.

    :param y: samples
    :param k: the number of moments
    :return: float64 array (k,)
    """
    power = np.array(y, dtype=np.float64)
    moments = np.empty(k)
    for m in range(k):
        moments[m] = power.mean()
        if m + 1 < k:
            power *= y
    return moments


@dataclass(frozen=True)
class PolyNormalizer:
    """The odd polynomial sum_n c_n x^n (n = 1, 3, ..., degree) of section 3.2.

    Only odd powers: Perlin noise is symmetric about 0 (appendix D.1), so the map keeps the
    mean at exactly 0.

    :param coefficients: c_1, c_3, ..., c_degree
    """

    coefficients: tuple[float, ...]

    @property
    def degree(self) -> int:
        """The degree 2 * len(coefficients) - 1."""
        return 2 * len(self.coefficients) - 1

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Map raw Perlin values to normalised ones (same dtype).

        :param x: raw Perlin values on a sampling line
        :return: the normalised values
        """
        dtype = x.dtype
        if len(self.coefficients) == 1:
            return x * dtype.type(self.coefficients[0])
        square = x * x
        total = np.full_like(x, self.coefficients[-1])
        for c in reversed(self.coefficients[:-1]):
            total *= square
            total += dtype.type(c)
        return total * x


@dataclass(frozen=True)
class QuantileNormalizer:
    """The exact map Phi^-1(F(x)) as a monotone table interpolated linearly (appendix D.3).

    :param x: strictly increasing quantiles of raw Perlin values
    :param z: the standard normal quantiles they map to
    """

    x: np.ndarray = dataclass_field(repr=False)
    z: np.ndarray = dataclass_field(repr=False)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Map raw Perlin values to normalised ones (same dtype; clamped to the table's ends).

        :param x: raw Perlin values on a sampling line
        :return: the normalised values
        """
        return np.interp(x, self.x, self.z).astype(x.dtype, copy=False)


Normalizer = PolyNormalizer | QuantileNormalizer


def _check_fit(degree: object, n_moments: object) -> None:
    if isinstance(degree, bool) or not isinstance(degree, int) or degree < 1 or degree % 2 == 0:
        raise ValueError(f"degree must be an odd integer >= 1 (1, 3, 5, ...), got {degree!r}")
    if isinstance(n_moments, bool) or not isinstance(n_moments, int) or n_moments < 2:
        raise ValueError(f"moments must be an integer >= 2, got {n_moments!r}")


def fit_poly(samples: np.ndarray, degree: int, n_moments: int) -> PolyNormalizer:
    """Fit the odd polynomial that minimises the moment error E of section 3.2.

    E(c) = sum_{m=1..k} (mean(Normalize(x)^m) - mu_m)^2 with mu_m the N(0, 1) moments.

    :param samples: raw Perlin samples along a sampling line
    :param degree: odd degree M >= 1
    :param n_moments: the number k >= 2 of moments matched
    :return: the fitted normaliser
    """
    # scipy's optimize costs more than half a second of imports; only fitting needs it.
    from scipy import optimize

    _check_fit(degree, n_moments)
    target = normal_moments(n_moments)
    x = np.asarray(samples, dtype=np.float64)
    powers = np.stack([x ** (2 * i + 1) for i in range(degree // 2 + 1)])

    def residuals(c: np.ndarray) -> np.ndarray:
        return raw_moments(c @ powers, n_moments) - target

    start = np.zeros(degree // 2 + 1)
    start[0] = 1.0 / x.std()
    result = optimize.least_squares(residuals, start, xtol=1e-12, ftol=1e-12, gtol=1e-12)
    return PolyNormalizer(tuple(float(c) for c in result.x))


def fit_quantile(samples: np.ndarray) -> QuantileNormalizer:
    """Tabulate Phi^-1(F(x)) with F the empirical CDF of `samples`, at z in [-4, 4].

    The table is made odd (x_k = -x_{-k}), as the law of Perlin noise is symmetric, so the
    normalised mean is exactly 0.

    :param samples: raw Perlin samples along a sampling line
    :return: the quantile normaliser
    """
    from scipy import stats

    q = np.quantile(np.asarray(samples, dtype=np.float64), stats.norm.cdf(_QUANTILE_Z))
    x = (q - q[::-1]) / 2
    if np.any(np.diff(x) <= 0):
        raise ValueError(
            f"{len(samples)} samples are too few for a strictly increasing quantile table"
        )
    return QuantileNormalizer(x, _QUANTILE_Z.copy())


@dataclass(frozen=True)
class NormalizerFit:
    """A polynomial fit and the moments it reaches, for `perlin-rl fit-normalizer`.

    :param normalizer: the fitted polynomial
    :param n_moments: the number of moments matched
    :param moments: the raw moments m = 1..max(k, 4) of the normalised samples
    :param raw_std: the std of the raw samples
    :param y_frac: the fractional offset of the sampling lines
    :param n_samples: the number of samples fitted on
    :param monotone: whether the polynomial increases over the range of the samples (a map
        that folds the range is no valid normaliser)
    """

    normalizer: PolyNormalizer
    n_moments: int
    moments: tuple[float, ...]
    raw_std: float
    y_frac: float
    n_samples: int
    monotone: bool

    def describe(self) -> str:
        """Return the coefficients and measured moments as printable lines."""
        target = normal_moments(len(self.moments))
        coefs = ", ".join(
            f"c{2 * i + 1}={c:.6f}" for i, c in enumerate(self.normalizer.coefficients)
        )
        lines = [
            f"degree {self.normalizer.degree}, {self.n_moments} moments matched, "
            f"{self.n_samples} samples on lines with offset {self.y_frac:.6f} "
            f"(raw std {self.raw_std:.6f})",
            f"coefficients: {coefs} ({'' if self.monotone else 'NOT '}monotone on the samples)",
            "moment  measured  N(0,1)",
        ]
        lines += [
            f"{m:>6}  {value:8.4f}  {t:6.1f}"
            for m, (value, t) in enumerate(zip(self.moments, target, strict=True), start=1)
        ]
        return "\n".join(lines)


def fit_normalizer(
    degree: int = SHIPPED_DEGREE,
    n_moments: int = SHIPPED_MOMENTS,
    n_samples: int = SHIPPED_SAMPLES,
    seed: int = 0,
    k_offset: float = math.pi,
) -> NormalizerFit:
    """Fit the polynomial normaliser on fresh samples and measure the moments it reaches.

    :param degree: odd degree M >= 1
    :param n_moments: the number k >= 2 of moments matched
    :param n_samples: the number of Perlin samples (>= 10000)
    :param seed: seed of the samples
    :param k_offset: the process's offset (only its fractional part matters)
    :return: the fit with its measured moments
    """
    if isinstance(n_samples, bool) or not isinstance(n_samples, int) or n_samples < 10_000:
        raise ValueError(f"samples must be an integer >= 10000, got {n_samples!r}")
    _check_fit(degree, n_moments)
    y_frac = line_fraction(k_offset)
    samples = sample_line_marginal(n_samples, y_frac, seed)
    poly = fit_poly(samples, degree, n_moments)
    y = poly(samples)
    moments = tuple(float(m) for m in raw_moments(y, max(n_moments, 4)))
    grid = np.linspace(samples.min(), samples.max(), 1001)
    monotone = bool(np.all(np.diff(poly(grid)) > 0))
    return NormalizerFit(
        poly, n_moments, moments, float(samples.std()), y_frac, n_samples, monotone
    )


@functools.cache
def _shipped() -> dict:
    return json.loads(SHIPPED_PATH.read_text())


@functools.cache
def get_normalizer(method: str, y_frac: float, field: str = PAPER_FIELD) -> Normalizer:
    """Return the normaliser for lines with offset `y_frac`: shipped, or fitted once and cached.

    The shipped fits are for the paper's field at the default offset frac(pi). Another offset
    or field changes the marginal law, so its normaliser is fitted on first use with the
    shipped settings and a fixed seed (about a second; the same lines always give the same
    map). "constant" is the published code's division by pi/20 on any lines.

    :param method: "poly", "quantile" or "constant"
    :param y_frac: the fractional offset of the lines
    :param field: the Perlin field, one of `perlin_rl.noise.fields.FIELDS`
    :return: the normaliser
    """
    check_choice("normalize", method, NORMALIZE_METHODS)
    if method == "constant":
        return PolyNormalizer((1.0 / PUBLISHED_DIVISOR,))
    shipped = _shipped()
    if field == PAPER_FIELD and abs(y_frac - shipped["y_frac"]) < 1e-12:
        if method == "poly":
            return PolyNormalizer(tuple(shipped["poly"]["coefficients"]))
        table = shipped["quantile"]
        return QuantileNormalizer(np.array(table["x"]), np.array(table["z"]))
    samples = sample_line_marginal(ON_THE_FLY_SAMPLES, y_frac, seed=0, field=field)
    if method == "poly":
        return fit_poly(samples, shipped["poly"]["degree"], shipped["poly"]["n_moments"])
    return fit_quantile(samples)


def write_shipped(
    path: Path = SHIPPED_PATH,
    degree: int = SHIPPED_DEGREE,
    n_moments: int = SHIPPED_MOMENTS,
    n_samples: int = SHIPPED_SAMPLES,
    seed: int = 0,
) -> None:
    """Refit both normalisers for the default offset frac(pi) and write them as JSON.

    :param path: the file to write (default: the one shipped in the package)
    :param degree: odd degree of the polynomial
    :param n_moments: the number of moments the polynomial matches
    :param n_samples: the number of Perlin samples
    :param seed: seed of the samples
    """
    y_frac = line_fraction(math.pi)
    samples = sample_line_marginal(n_samples, y_frac, seed)
    poly = fit_poly(samples, degree, n_moments)
    quantile = fit_quantile(samples)
    data = {
        "y_frac": y_frac,
        "n_samples": n_samples,
        "seed": seed,
        "poly": {"degree": degree, "n_moments": n_moments, "coefficients": poly.coefficients},
        "quantile": {"x": quantile.x.tolist(), "z": quantile.z.tolist()},
    }
    path.write_text(json.dumps(data, indent=1) + "\n")
