"""The Perlin noise process of section 3.1: smooth, temporally correlated N(0, 1) exploration.

eps[e, i] at step t of env e is Normalize(Perlin2D(t * k_speed, y_i)) with the env's episode seed.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from perlin_rl.noise.base import check_positive
from perlin_rl.noise.block import BlockNoise
from perlin_rl.noise.lines import line_fraction, line_values
from perlin_rl.noise.normalize import NORMALIZE_METHODS, Normalizer, get_normalizer

DEFAULT_K_SPEED = 0.33
DEFAULT_K_OFFSET = math.pi


def check_normalize(normalize: object) -> str:
    """Return `normalize` if it names a normaliser, else raise ValueError.

    :param normalize: the candidate method name
    :return: the method name
    """
    if normalize not in NORMALIZE_METHODS:
        raise ValueError(
            f"unknown normalize {normalize!r}; choose one of: {', '.join(NORMALIZE_METHODS)}"
        )
    return str(normalize)


def check_k_speed(k_speed: object, name: str = "k_speed") -> float:
    """Return `k_speed` as a float if it is finite, > 0 and not an integer, else raise.

    An integer step lands every sample on a lattice column, where the marginal law differs
    (std 0.54 after the normaliser) and consecutive samples are independent.

    :param k_speed: the candidate step length along the sampling lines
    :param name: the parameter name used in the error message
    :return: the step length
    """
    speed = check_positive(k_speed, name)
    if speed.is_integer():
        raise ValueError(
            f"{name} must not be an integer, got {k_speed!r}: every step would land on a "
            "lattice column; use a value such as 0.33"
        )
    return speed


class PerlinNoise(BlockNoise):
    """Perlin noise sampled along one line per action dimension, normalised to N(0, 1).

    Dimension i reads the line y_i = 2 i + frac(k_offset): every line has the same fractional
    offset, hence the same marginal law, and uses its own two lattice rows, hence dimensions
    are independent. Each env draws its own Perlin seed at every reset and restarts at t = 0.

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator that draws episode seeds (None = fresh entropy)
    :param k_speed: step length along the line (> 0, not an integer); the smoothness knob:
        lower is smoother, about 1 / k_speed steps per lattice cell. The paper uses 0.33.
    :param k_offset: sets the fractional offset of the lines; only frac(k_offset) matters and
        must not be 0. The shipped normalisers are for the default pi; other offsets get a
        normaliser fitted on first use (about a second).
    :param normalize: "poly" (the paper's first-order polynomial: exact unit variance) or
        "quantile" (the exact map to N(0, 1), KS distance < 0.01)
    """

    kind = "perlin"

    def __init__(
        self,
        shape: int | tuple[int, ...],
        seed: int | None = None,
        k_speed: float = DEFAULT_K_SPEED,
        k_offset: float = DEFAULT_K_OFFSET,
        normalize: str = "poly",
    ) -> None:
        super().__init__(shape, seed)
        self._k_speed = check_k_speed(k_speed)
        self._y_frac = line_fraction(k_offset)
        self._k_offset = float(k_offset)
        self._normalize = check_normalize(normalize)
        self._normalizer: Normalizer = get_normalizer(self._normalize, self._y_frac)
        self._start()

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""
        return {"k_speed": self._k_speed, "k_offset": self._k_offset, "normalize": self._normalize}

    def _values(self, seeds: np.ndarray, start: np.ndarray, n_steps: int) -> np.ndarray:
        raw = line_values(seeds[:, 0], start, n_steps, self._k_speed, self._y_frac, self._n_dims)
        return self._normalizer(raw)
