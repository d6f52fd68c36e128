"""Harmonic and dirty Perlin in JAX: the compositions of the numpy `compositions` module."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import jax
import numpy as np

from perlin_rl.jax.block import seed_of
from perlin_rl.jax.hashing import U64
from perlin_rl.jax.perlin import hashed_normal
from perlin_rl.jax.perlin_process import PerlinNoise, Position, scale_position
from perlin_rl.noise.base import check_int_at_least


@dataclass(frozen=True)
class HarmonicPerlinNoise(PerlinNoise):
    """Octave i has amplitude 1/2^i and speed 2^i k_speed; unit variance (appendix F).

    :param n_dims: the number of action dimensions
    :param k_speed: speed of the first octave, or a schedule of it (see PerlinNoise)
    :param k_offset: sets the fractional offset of the lines
    :param normalize: "poly", "quantile" or "constant", applied to every octave
    :param field: "paper" or "perlin-noise", the field of every octave
    :param restart: "episode" or "never" (see PerlinNoise)
    :param lines: "per_env" or "shared" (see PerlinNoise)
    :param octaves: the number of octaves (>= 1)
    """

    kind = "harmonic_perlin"
    octaves: int = 3

    def __post_init__(self) -> None:
        check_int_at_least(self.octaves, "octaves", 1)
        super().__post_init__()

    def speed_scales(self) -> dict[str, int]:
        """Octave i reads its lines at 2^i k_speed."""
        return {
            "k_speed" if octave == 0 else f"k_speed * 2^{octave} (octave {octave})": 2**octave
            for octave in range(self.octaves)
        }

    @property
    def n_seeds(self) -> int:
        """One episode seed per octave."""
        return self.octaves

    def _weights(self) -> np.ndarray:
        amplitudes = 0.5 ** np.arange(self.octaves)
        return (amplitudes / math.sqrt(float(np.sum(amplitudes**2)))).astype(np.float32)

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return the weighted sum of octaves, shape (..., n_dims); see `SeededNoise.values`."""
        if self.schedule is not None:
            return super().values(seeds, steps)  # refused there, with the reason
        total = 0.0
        for octave, weight in enumerate(self._weights()):
            speed = float(self.k_speed) * 2**octave
            total = total + weight * self.line(seed_of(seeds, octave), steps, speed)
        return total

    def values_at(self, seeds: U64, steps: jax.Array, position: Position) -> jax.Array:
        """Return the weighted sum of octaves at 2^i times the base `position`."""
        total = 0.0
        for octave, weight in enumerate(self._weights()):
            octave_position = scale_position(position, 2**octave)
            total = total + weight * self.line_at(seed_of(seeds, octave), octave_position)
        return total


@dataclass(frozen=True)
class DirtyPerlinNoise(PerlinNoise):
    """Perlin mixed with white noise: (f w + (1 - f) p) / sqrt(f^2 + (1 - f)^2) (appendix F).

    :param n_dims: the number of action dimensions
    :param k_speed: speed of the Perlin part, or a schedule of it (see PerlinNoise)
    :param k_offset: sets the fractional offset of the lines
    :param normalize: "poly", "quantile" or "constant", applied to the Perlin part
    :param field: "paper" or "perlin-noise", the field of the Perlin part
    :param restart: "episode" or "never", for both parts (see PerlinNoise)
    :param lines: "per_env" or "shared", for the Perlin part (see PerlinNoise)
    :param dirty_ratio: the weight f in [0, 1] of the white part; the paper shows 1/3
    """

    kind = "dirty_perlin"
    dirty_ratio: float = field(default=1 / 3)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 <= self.dirty_ratio <= 1.0:
            raise ValueError(f"dirty_ratio must be a number in [0, 1], got {self.dirty_ratio!r}")

    @property
    def n_seeds(self) -> int:
        """A Perlin seed and a white seed."""
        return 2

    def _mix(self, perlin: jax.Array, seeds: U64, steps: jax.Array) -> jax.Array:
        f = self.dirty_ratio
        scale = math.sqrt(f**2 + (1 - f) ** 2)
        white = hashed_normal(seed_of(seeds, 1), steps, self.n_dims)
        return np.float32((1 - f) / scale) * perlin + np.float32(f / scale) * white

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return the mixture, shape (..., n_dims); see `SeededNoise.values`."""
        return self._mix(super().values(seeds, steps), seeds, steps)

    def values_at(self, seeds: U64, steps: jax.Array, position: Position) -> jax.Array:
        """Return the mixture with the Perlin part at `position`, the white part at `steps`."""
        return self._mix(super().values_at(seeds, steps, position), seeds, steps)
