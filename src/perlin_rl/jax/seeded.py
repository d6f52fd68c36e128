"""Noises that are a pure function of (episode seeds, step): white, Perlin, harmonic, dirty.

The state is (PRNG key, episode seeds, step) per env; a reset draws new seeds for the envs
whose done flag is set and restarts them at step 0, as the numpy `BlockNoise` does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax.base import JaxNoise, check_n_envs
from perlin_rl.jax.hashing import U64, random_u64
from perlin_rl.jax.perlin import hashed_normal, line_values, normalizer_fn
from perlin_rl.noise.base import DEFAULT_RESTART, check_int_at_least, check_restart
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


class SeededState(NamedTuple):
    """The state of a seeded noise: everything its next values depend on.

    :ivar key: the PRNG key that draws the next episode seeds
    :ivar seeds: the episode seeds, shape (n_envs, n_seeds)
    :ivar steps: int32 (n_envs,), the next step of each env's episode
    """

    key: jax.Array
    seeds: U64
    steps: jax.Array


def state_of_process(process: Any, key: jax.Array | None = None) -> SeededState:
    """Return the JAX state that continues a numpy seeded process where it stands.

    The JAX noise of the same kind and parameters then gives the numpy process's values (to
    float32 rounding) until an episode restarts: its next episode seeds come from `key`.

    :param process: a `perlin_rl.noise` Perlin kind or white noise (its `state_dict()`)
    :param key: the PRNG key of the next episode seeds; None: `jax.random.key(0)`
    """
    saved = process.state_dict()
    return SeededState(
        jax.random.key(0) if key is None else key,
        U64.from_numpy(saved["episode_seeds"]),
        jnp.asarray(saved["steps"], jnp.int32),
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


def _seed(seeds: U64, index: int) -> U64:
    return U64(seeds.hi[..., index], seeds.lo[..., index])


@dataclass(frozen=True)
class WhiteNoise(SeededNoise):
    """I.i.d. N(0, 1), hashed from (episode seed, step) like dirty Perlin's white part.

    :param n_dims: the number of action dimensions
    """

    kind = "white"

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return i.i.d. N(0, 1) of shape (..., n_dims); see `SeededNoise.values`."""
        return hashed_normal(_seed(seeds, 0), steps, self.n_dims)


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
        return self.line(_seed(seeds, 0), steps, self.k_speed)

    def reset(self, state: SeededState, done: jax.Array) -> SeededState:
        """Restart ended episodes as `SeededNoise.reset`; with restart "never" change nothing.

        :param state: the state
        :param done: bool (n_envs,)
        """
        return state if self.restart == "never" else super().reset(state, done)


@dataclass(frozen=True)
class HarmonicPerlinNoise(PerlinNoise):
    """Octave i has amplitude 1/2^i and speed 2^i k_speed; unit variance (appendix F).

    :param n_dims: the number of action dimensions
    :param k_speed: speed of the first octave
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
        super().__post_init__()
        check_int_at_least(self.octaves, "octaves", 1)
        for octave in range(1, self.octaves):
            check_k_speed(self.k_speed * 2**octave, f"k_speed * 2^{octave} (octave {octave})")

    @property
    def n_seeds(self) -> int:
        """One episode seed per octave."""
        return self.octaves

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return the weighted sum of octaves, shape (..., n_dims); see `SeededNoise.values`."""
        amplitudes = 0.5 ** np.arange(self.octaves)
        weights = (amplitudes / math.sqrt(float(np.sum(amplitudes**2)))).astype(np.float32)
        total = 0.0
        for octave, weight in enumerate(weights):
            speed = self.k_speed * 2**octave
            total = total + weight * self.line(_seed(seeds, octave), steps, speed)
        return total


@dataclass(frozen=True)
class DirtyPerlinNoise(PerlinNoise):
    """Perlin mixed with white noise: (f w + (1 - f) p) / sqrt(f^2 + (1 - f)^2) (appendix F).

    :param n_dims: the number of action dimensions
    :param k_speed: speed of the Perlin part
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

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return the mixture, shape (..., n_dims); see `SeededNoise.values`."""
        f = self.dirty_ratio
        scale = math.sqrt(f**2 + (1 - f) ** 2)
        perlin = super().values(seeds, steps)
        white = hashed_normal(_seed(seeds, 1), steps, self.n_dims)
        return np.float32((1 - f) / scale) * perlin + np.float32(f / scale) * white
