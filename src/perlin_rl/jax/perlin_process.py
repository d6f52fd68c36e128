"""The Perlin process of section 3.1 in JAX: the values of the numpy `PerlinNoise`."""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp

from perlin_rl.jax.block import SeededNoise, SeededState, seed_of
from perlin_rl.jax.hashing import U64
from perlin_rl.jax.perlin import line_values, normalizer_fn
from perlin_rl.noise.base import DEFAULT_RESTART, check_restart
from perlin_rl.noise.fields import PAPER_FIELD, check_field
from perlin_rl.noise.lines import line_fraction
from perlin_rl.noise.perlin_process import (
    DEFAULT_K_OFFSET,
    DEFAULT_K_SPEED,
    DEFAULT_LINES,
    DEFAULT_NORMALIZE,
    check_k_speed,
    check_lines,
    check_normalize,
)


@dataclass(frozen=True)
class PerlinNoise(SeededNoise):
    """The Perlin process of section 3.1: `perlin_rl.noise.PerlinNoise`'s values, in JAX.

    The parameters, their defaults and their checks are the numpy process's.

    :param n_dims: the number of action dimensions
    :param k_speed: step length along the line (> 0, not an integer); the paper's 0.33
    :param k_offset: only frac(k_offset) matters; the shipped normalisers are for pi
    :param normalize: "poly" (the paper's), "quantile" or "constant" (the published code's
        division by pi/20)
    :param field: "paper" or "perlin-noise" (the package field the published code samples)
    :param restart: "episode" (a reset draws a new seed and restarts at step 0) or "never"
        (the published code: seeds drawn once, every env's step runs on across episode ends)
    :param lines: "per_env" or "shared" (env e's dimension i reads line e * n_dims + i of
        env 0's field, the env axis being the last axis of the steps; needs restart "never")
    """

    kind = "perlin"
    k_speed: float = DEFAULT_K_SPEED
    k_offset: float = DEFAULT_K_OFFSET
    normalize: str = DEFAULT_NORMALIZE
    field: str = PAPER_FIELD
    restart: str = DEFAULT_RESTART
    lines: str = DEFAULT_LINES

    def __post_init__(self) -> None:
        super().__post_init__()
        check_k_speed(self.k_speed)
        check_normalize(self.normalize)
        line_fraction(self.k_offset)
        check_field(self.field)
        check_lines(self.lines, check_restart(self.restart))

    def line(self, seed: U64, steps: jax.Array, k_speed: float) -> jax.Array:
        """Return the normalised field on the env's sampling lines at speed `k_speed`.

        :param seed: one Perlin seed per env, shape (...)
        :param steps: int32 steps of the same shape
        :param k_speed: the step length along the lines
        :return: float32 array (..., n_dims)
        """
        y_frac = line_fraction(self.k_offset)
        first_line: jax.Array | int = 0
        if self.lines == "shared":
            # As numpy: every env on env 0's field and step (the steps are equal: no restarts).
            seed = U64(*(jnp.broadcast_to(half[..., :1], half.shape) for half in seed))
            steps = jnp.broadcast_to(steps[..., :1], steps.shape)
            first_line = jnp.arange(steps.shape[-1], dtype=jnp.int32) * self.n_dims
        raw = line_values(seed, steps, k_speed, y_frac, self.n_dims, self.field, first_line)
        return normalizer_fn(self.normalize, y_frac, self.field)(raw)

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return normalised Perlin noise of shape (..., n_dims); see `SeededNoise.values`."""
        return self.line(seed_of(seeds, 0), steps, self.k_speed)

    def reset(self, state: SeededState, done: jax.Array) -> SeededState:
        """Restart ended episodes as `SeededNoise.reset`; with restart "never" change nothing.

        :param state: the state
        :param done: bool (n_envs,)
        """
        return state if self.restart == "never" else super().reset(state, done)
