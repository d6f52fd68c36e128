"""The base of the JAX noises that are a pure function of (episode seeds, step), as numpy's block.

The state is (PRNG key, episode seeds, step) per env; a reset draws new seeds for the envs
whose done flag is set and restarts them at step 0, as the numpy `BlockNoise` does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax.base import JaxNoise, check_n_envs
from perlin_rl.jax.hashing import U64, random_u64


class SeededState(NamedTuple):
    """The state of a seeded noise: everything its next values depend on.

    :ivar key: the PRNG key that draws the next episode seeds
    :ivar seeds: the episode seeds, shape (n_envs, n_seeds)
    :ivar steps: int32 (n_envs,), the next step of each env's episode
    """

    key: jax.Array
    seeds: U64
    steps: jax.Array


class ScheduledState(NamedTuple):
    """The state of a Perlin noise whose k_speed is a schedule: `SeededState` and the positions.

    Env e's position at step t is origin_e + (t - origin_step_e) * speed; a change of speed
    moves the steps at the old one into the origin.

    :ivar key: the PRNG key that draws the next episode seeds
    :ivar seeds: the episode seeds, shape (n_envs, n_seeds)
    :ivar steps: int32 (n_envs,), the next step of each env's episode
    :ivar origin_column: int32 (n_envs,), the lattice column of the origin
    :ivar origin_fraction: float32 (n_envs,), the origin's place in that cell, in [0, 1)
    :ivar origin_step: int32 (n_envs,), the step at which the current speed began
    :ivar speed: float32 scalar, the current speed
    """

    key: jax.Array
    seeds: U64
    steps: jax.Array
    origin_column: jax.Array
    origin_fraction: jax.Array
    origin_step: jax.Array
    speed: jax.Array


def state_of_process(process: Any, key: jax.Array | None = None) -> Any:
    """Return the JAX state that continues a numpy seeded process where it stands.

    The JAX noise of the same kind and parameters then gives the numpy process's values (to
    float32 rounding) until an episode restarts: its next episode seeds come from `key`. A
    process with a k_speed schedule gives a `ScheduledState`
    (its positions, and its current speed in float32).

    :param process: a `perlin_rl.noise` Perlin kind or white noise (its `state_dict()`)
    :param key: the PRNG key of the next episode seeds; None: `jax.random.key(0)`
    """
    saved = process.state_dict()
    state = SeededState(
        jax.random.key(0) if key is None else key,
        U64.from_numpy(saved["episode_seeds"]),
        jnp.asarray(saved["steps"], jnp.int32),
    )
    if "origin" not in saved:
        return state
    column = np.floor(saved["origin"])
    return ScheduledState(
        *state,
        jnp.asarray(column, jnp.int32),
        jnp.asarray(saved["origin"] - column, jnp.float32),
        jnp.asarray(saved["origin_step"], jnp.int32),
        jnp.float32(process.k_speed),
    )


@dataclass(frozen=True)
class SeededNoise(JaxNoise):
    """A noise given by `values(seeds, steps)`; subclasses say how many seeds an episode has.

    :param n_dims: the number of action dimensions
    """

    @property
    def n_seeds(self) -> int:
        """The number of episode seeds of each env."""
        return 1

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return the noise of the given steps; a pure function, so vmap and jit freely.

        :param seeds: episode seeds of shape (..., n_seeds)
        :param steps: int32 steps of shape (...)
        :return: float32 array (..., n_dims)
        """
        raise NotImplementedError

    def init(self, key: jax.Array, n_envs: int) -> SeededState:
        """Draw the first episode seeds of `n_envs` envs, all at step 0.

        :param key: a PRNG key
        :param n_envs: the number of envs
        """
        check_n_envs(n_envs)
        key, draw = jax.random.split(key)
        return SeededState(
            key, random_u64(draw, (n_envs, self.n_seeds)), jnp.zeros(n_envs, jnp.int32)
        )

    def sample(self, state: SeededState) -> tuple[jax.Array, SeededState]:
        """Return the current step of every env and advance the steps.

        :param state: the state
        :return: float32 (n_envs, n_dims) and the next state
        """
        return self.values(state.seeds, state.steps), state._replace(steps=state.steps + 1)

    def reset(self, state: SeededState, done: jax.Array) -> SeededState:
        """Draw new episode seeds for the envs whose episode ended and restart them.

        :param state: the state
        :param done: bool (n_envs,)
        """
        key, draw = jax.random.split(state.key)
        fresh = random_u64(draw, state.seeds.hi.shape)
        mask = done[:, None]
        seeds = U64(
            jnp.where(mask, fresh.hi, state.seeds.hi), jnp.where(mask, fresh.lo, state.seeds.lo)
        )
        return SeededState(key, seeds, jnp.where(done, 0, state.steps))


def seed_of(seeds: U64, index: int) -> U64:
    """Return the episode seeds of column `index`: one seed per env (and per lane).

    :param seeds: the episode seeds of a `SeededState`, (..., n_seeds)
    :param index: the column, e.g. an octave of harmonic Perlin
    """
    return U64(seeds.hi[..., index], seeds.lo[..., index])
