"""Compositions of Perlin noise from appendix F: harmonic (fractal) Perlin and dirty Perlin.

Both trade smoothness for finer structure and keep a unit-variance marginal.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np

from perlin_rl.noise.base import DEFAULT_RESTART, check_int_at_least
from perlin_rl.noise.fields import PAPER_FIELD
from perlin_rl.noise.hashing import chain, seed_key, standard_normal_pair
from perlin_rl.noise.perlin_process import (
    DEFAULT_K_OFFSET,
    DEFAULT_LINES,
    DEFAULT_NORMALIZE,
    PerlinLineNoise,
)
from perlin_rl.noise.schedules import DEFAULT_K_SPEED, KSpeedLike


def hashed_normal(seeds: np.ndarray, start: np.ndarray, n_steps: int, n_dims: int) -> np.ndarray:
    """Return i.i.d. N(0, 1) values that are a pure function of (seed, step, dimension).

    :param seeds: uint64 array (m,)
    :param start: int64 array (m,) of first steps
    :param n_steps: the number of steps
    :param n_dims: the number of dimensions
    :return: float32 array (n_steps, m, n_dims)
    """
    steps = start[None, :] + np.arange(n_steps)[:, None]
    key = chain(seed_key(seeds)[None, :], steps)[..., None]
    first, second = standard_normal_pair(chain(key, np.arange((n_dims + 1) // 2)), np.float32)
    return np.concatenate([first, second], axis=-1)[..., :n_dims]


class HarmonicPerlinNoise(PerlinLineNoise):
    """A sum of independent Perlin octaves: octave i has amplitude 1/2^i and speed 2^i k_speed.

    The sum is divided by sqrt(sum_i 1/4^i), the exact std of a sum of independent
    unit-variance octaves, so the marginal std stays 1. More octaves add finer, less smooth
    detail; many octaves behave like pink noise (appendix F).

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator that draws episode seeds (None = fresh entropy)
    :param octaves: the number of octaves (>= 1; 1 is plain Perlin noise)
    :param k_speed: speed of the first octave (> 0; no octave's speed may be an integer), or a
        schedule of it (see PerlinNoise)
    :param k_offset: sets the fractional offset of the sampling lines (see PerlinNoise)
    :param normalize: "poly", "quantile" or "constant", applied to every octave
    :param field: "paper" or "perlin-noise", the field of every octave (see PerlinNoise)
    :param restart: "episode" or "never" (see PerlinNoise)
    :param lines: "per_env" or "shared" (see PerlinNoise)
    """

    kind = "harmonic_perlin"

    def __init__(
        self,
        shape: int | tuple[int, ...],
        seed: int | None = None,
        octaves: int = 3,
        k_speed: KSpeedLike = DEFAULT_K_SPEED,
        k_offset: float = DEFAULT_K_OFFSET,
        normalize: str = DEFAULT_NORMALIZE,
        field: str = PAPER_FIELD,
        restart: str = DEFAULT_RESTART,
        lines: str = DEFAULT_LINES,
    ) -> None:
        self._octaves = check_int_at_least(octaves, "octaves", 1)
        super().__init__(
            shape, seed, self._octaves, k_speed, k_offset, normalize, field, restart, lines
        )
        amplitudes = 0.5 ** np.arange(self._octaves)
        self._weights = (amplitudes / math.sqrt(float(np.sum(amplitudes**2)))).astype(np.float32)
        self._start()

    def _speed_scales(self) -> dict[str, float]:
        """Octave i reads its lines at 2^i k_speed."""
        return {
            "k_speed" if octave == 0 else f"k_speed * 2^{octave} (octave {octave})": 2**octave
            for octave in range(self._octaves)
        }

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""
        return {"octaves": self._octaves, **super().params}

    def _values(
        self, seeds: np.ndarray, start: np.ndarray, n_steps: int, envs: np.ndarray
    ) -> np.ndarray:
        total = np.zeros((n_steps, seeds.shape[0], self._n_dims), dtype=np.float32)
        for octave, weight in enumerate(self._weights):
            total += weight * self._line(seeds[:, octave], start, n_steps, envs, 2**octave)
        return total


class DirtyPerlinNoise(PerlinLineNoise):
    """Perlin noise mixed with white noise: (f w + (1 - f) p) / sqrt(f^2 + (1 - f)^2).

    A cheap stand-in for harmonic Perlin with many octaves (appendix F); f = 0 is plain Perlin
    noise, f = 1 white noise. The white part is a pure function of (episode seed, step).

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator that draws episode seeds (None = fresh entropy)
    :param dirty_ratio: the weight f in [0, 1] of the white part; the paper shows 1/3
    :param k_speed: speed of the Perlin part (> 0, not an integer), or a schedule of it (see
        PerlinNoise)
    :param k_offset: sets the fractional offset of the sampling lines (see PerlinNoise)
    :param normalize: "poly", "quantile" or "constant", applied to the Perlin part
    :param field: "paper" or "perlin-noise", the field of the Perlin part (see PerlinNoise)
    :param restart: "episode" or "never", for both parts (see PerlinNoise)
    :param lines: "per_env" or "shared", for the Perlin part (see PerlinNoise)
    """

    kind = "dirty_perlin"

    def __init__(
        self,
        shape: int | tuple[int, ...],
        seed: int | None = None,
        dirty_ratio: float = 1 / 3,
        k_speed: KSpeedLike = DEFAULT_K_SPEED,
        k_offset: float = DEFAULT_K_OFFSET,
        normalize: str = DEFAULT_NORMALIZE,
        field: str = PAPER_FIELD,
        restart: str = DEFAULT_RESTART,
        lines: str = DEFAULT_LINES,
    ) -> None:
        super().__init__(shape, seed, 2, k_speed, k_offset, normalize, field, restart, lines)
        if (
            isinstance(dirty_ratio, bool)
            or not isinstance(dirty_ratio, Real)
            or not 0.0 <= dirty_ratio <= 1.0
        ):
            raise ValueError(f"dirty_ratio must be a number in [0, 1], got {dirty_ratio!r}")
        self._dirty_ratio = float(dirty_ratio)
        f = self._dirty_ratio
        scale = math.sqrt(f**2 + (1 - f) ** 2)
        self._white_weight = np.float32(f / scale)
        self._perlin_weight = np.float32((1 - f) / scale)
        self._start()

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""
        return {"dirty_ratio": self._dirty_ratio, **super().params}

    def _values(
        self, seeds: np.ndarray, start: np.ndarray, n_steps: int, envs: np.ndarray
    ) -> np.ndarray:
        perlin = self._line(seeds[:, 0], start, n_steps, envs)
        white = hashed_normal(seeds[:, 1], start, n_steps, self._n_dims)
        return self._perlin_weight * perlin + self._white_weight * white
