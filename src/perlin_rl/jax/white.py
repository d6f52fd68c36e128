"""White noise in JAX: i.i.d. N(0, 1) hashed from (episode seed, step)."""

from __future__ import annotations

from dataclasses import dataclass

import jax

from perlin_rl.jax.block import SeededNoise, seed_of
from perlin_rl.jax.hashing import U64
from perlin_rl.jax.perlin import hashed_normal


@dataclass(frozen=True)
class WhiteNoise(SeededNoise):
    """I.i.d. N(0, 1), hashed from (episode seed, step) like dirty Perlin's white part.

    :param n_dims: the number of action dimensions
    """

    kind = "white"

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return i.i.d. N(0, 1) of shape (..., n_dims); see `SeededNoise.values`."""
        return hashed_normal(seed_of(seeds, 0), steps, self.n_dims)
