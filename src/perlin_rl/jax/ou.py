"""Ornstein-Uhlenbeck noise in JAX at unit variance, as `perlin_rl.noise.OUNoise`.

x_{t+1} = a x_t + sqrt(1 - a^2) w_t with a = exp(-theta dt); episodes start from N(0, 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp

from perlin_rl.jax.base import JaxNoise, check_n_envs
from perlin_rl.noise.base import check_positive


class OUState(NamedTuple):
    """The state of OU noise.

    :ivar key: the PRNG key of the next increments
    :ivar x: float32 (n_envs, n_dims), the current value
    """

    key: jax.Array
    x: jax.Array


@dataclass(frozen=True)
class OUNoise(JaxNoise):
    """Mean-reverting noise whose marginal is N(0, 1) at every step; lag-1 correlation a.

    :param n_dims: the number of action dimensions
    :param theta: the mean-reversion rate (> 0); SB3's default 0.15
    :param dt: the time step (> 0); SB3's default 0.01
    """

    kind = "ou"
    theta: float = 0.15
    dt: float = 1e-2

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive(self.theta, "theta")
        check_positive(self.dt, "dt")

    def init(self, key: jax.Array, n_envs: int) -> OUState:
        """Draw the start of every env from N(0, 1); see `JaxNoise.init`."""
        check_n_envs(n_envs)
        key, draw = jax.random.split(key)
        return OUState(key, jax.random.normal(draw, (n_envs, self.n_dims)))

    def sample(self, state: OUState) -> tuple[jax.Array, OUState]:
        """Return the current value and advance one exact OU step; see `JaxNoise.sample`."""
        key, draw = jax.random.split(state.key)
        decay = math.exp(-self.theta * self.dt)
        kick = math.sqrt(-math.expm1(-2 * self.theta * self.dt))
        x = decay * state.x + kick * jax.random.normal(draw, state.x.shape)
        return state.x, OUState(key, x)

    def reset(self, state: OUState, done: jax.Array) -> OUState:
        """Redraw ended episodes from N(0, 1); see `JaxNoise.reset`."""
        key, draw = jax.random.split(state.key)
        fresh = jax.random.normal(draw, state.x.shape)
        return OUState(key, jnp.where(done[:, None], fresh, state.x))
