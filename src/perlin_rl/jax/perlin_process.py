"""The Perlin process of section 3.1 in JAX: the values of the numpy `PerlinNoise`.

A k_speed schedule carries each env's position on its lines in the state (`ScheduledState`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp

from perlin_rl.jax.block import ScheduledState, SeededNoise, SeededState, seed_of
from perlin_rl.jax.hashing import U64
from perlin_rl.jax.perlin import line_offset, line_position, line_values_at, normalizer_fn
from perlin_rl.noise.base import DEFAULT_RESTART, check_restart
from perlin_rl.noise.fields import PAPER_FIELD, check_field
from perlin_rl.noise.lines import line_fraction
from perlin_rl.noise.perlin_process import (
    DEFAULT_K_OFFSET,
    DEFAULT_LINES,
    DEFAULT_NORMALIZE,
    check_lines,
    check_normalize,
)
from perlin_rl.noise.schedules import (
    DEFAULT_K_SPEED,
    KSpeedLike,
    KSpeedSchedule,
    as_k_speed,
    check_scaled_k_speed,
)

Position = tuple[jax.Array, jax.Array]
"""A position on the lines: int32 lattice columns and float32 fractions in [0, 1)."""


def add_positions(column: jax.Array, fraction: jax.Array, other: Position) -> Position:
    """Return the sum of two positions, its fraction back in [0, 1).

    :param column: int32 columns
    :param fraction: float32 fractions in [0, 1)
    :param other: the position added
    """
    total = fraction + other[1]
    carry = jnp.floor(total)
    return column + other[0] + carry.astype(jnp.int32), total - carry


def scale_position(position: Position, factor: int) -> Position:
    """Return a position times a power of two, exactly (a harmonic octave's).

    :param position: the position
    :param factor: a power of two
    """
    column, fraction = position
    scaled = fraction * jnp.float32(factor)
    whole = jnp.floor(scaled)
    return column * factor + whole.astype(jnp.int32), scaled - whole


@dataclass(frozen=True)
class PerlinNoise(SeededNoise):
    """The Perlin process of section 3.1: `perlin_rl.noise.PerlinNoise`'s values, in JAX.

    The parameters, their defaults and their checks are the numpy process's. A k_speed
    schedule (``"lin_<start>_<end>"`` or a callable of progress_remaining) makes the state a
    `ScheduledState`, and `set_progress` (the many-seed PPO calls it at each rollout's start)
    takes the schedule's speed from the next step on; the schedule is evaluated inside jit
    in float32, so a callable must be JAX-traceable. A number keeps `SeededState` and the
    values of a constant speed bit for bit.

    :param n_dims: the number of action dimensions
    :param k_speed: step length along the line (> 0, not an integer); the paper's 0.33; or a
        schedule of it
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
    k_speed: KSpeedLike = DEFAULT_K_SPEED
    k_offset: float = DEFAULT_K_OFFSET
    normalize: str = DEFAULT_NORMALIZE
    field: str = PAPER_FIELD
    restart: str = DEFAULT_RESTART
    lines: str = DEFAULT_LINES

    def __post_init__(self) -> None:
        super().__post_init__()
        # Frozen: the checked form (a float or a schedule) replaces what was given.
        object.__setattr__(self, "k_speed", as_k_speed(self.k_speed))
        for name, scale in self.speed_scales().items():
            check_scaled_k_speed(self.k_speed, scale, name)
        check_normalize(self.normalize)
        line_fraction(self.k_offset)
        check_field(self.field)
        check_lines(self.lines, check_restart(self.restart))

    def speed_scales(self) -> dict[str, int]:
        """Return the factors of k_speed the noise reads its lines at, by their check's name."""
        return {"k_speed": 1}

    @property
    def schedule(self) -> KSpeedSchedule | None:
        """The k_speed schedule, or None for a constant speed."""
        return self.k_speed if isinstance(self.k_speed, KSpeedSchedule) else None

    def line(self, seed: U64, steps: jax.Array, k_speed: float) -> jax.Array:
        """Return the normalised field on the env's sampling lines at speed `k_speed`.

        :param seed: one Perlin seed per env, shape (...)
        :param steps: int32 steps of the same shape
        :param k_speed: the step length along the lines
        :return: float32 array (..., n_dims)
        """
        return self.line_at(seed, line_position(steps, k_speed))

    def line_at(self, seed: U64, position: Position) -> jax.Array:
        """Return the normalised field on the env's sampling lines at `position`.

        :param seed: one Perlin seed per env, shape (...)
        :param position: the positions of the same shape
        :return: float32 array (..., n_dims)
        """
        column, fraction = position
        y_frac = line_fraction(self.k_offset)
        first_line: jax.Array | int = 0
        if self.lines == "shared":
            # As numpy: every env on env 0's field and step (the steps are equal: no restarts).
            seed = U64(*(jnp.broadcast_to(half[..., :1], half.shape) for half in seed))
            column = jnp.broadcast_to(column[..., :1], column.shape)
            fraction = jnp.broadcast_to(fraction[..., :1], fraction.shape)
            first_line = jnp.arange(column.shape[-1], dtype=jnp.int32) * self.n_dims
        raw = line_values_at(seed, column, fraction, y_frac, self.n_dims, self.field, first_line)
        return normalizer_fn(self.normalize, y_frac, self.field)(raw)

    def values(self, seeds: U64, steps: jax.Array) -> jax.Array:
        """Return normalised Perlin noise of shape (..., n_dims); see `SeededNoise.values`.

        :raises ValueError: for a schedule, whose values depend on the speeds so far
        """
        if self.schedule is not None:
            raise ValueError(
                "a Perlin noise with a k_speed schedule has no values(seeds, steps): its "
                "positions are the running sum of its speeds; use sample(state)"
            )
        return self.line(seed_of(seeds, 0), steps, float(self.k_speed))

    def values_at(self, seeds: U64, steps: jax.Array, position: Position) -> jax.Array:
        """Return the noise at the base position of each env (its octave 0's, for harmonic).

        :param seeds: episode seeds of shape (..., n_seeds)
        :param steps: int32 episode steps of shape (...)
        :param position: the positions on the lines at the base speed, of shape (...)
        :return: float32 array (..., n_dims)
        """
        return self.line_at(seed_of(seeds, 0), position)

    def init(self, key: jax.Array, n_envs: int) -> SeededState | ScheduledState:
        """Draw the first episode seeds of `n_envs` envs, all at step 0 (and position 0).

        :param key: a PRNG key
        :param n_envs: the number of envs
        """
        state = super().init(key, n_envs)
        schedule = self.schedule
        if schedule is None:
            return state
        zeros = jnp.zeros(n_envs, jnp.int32)
        speed = jnp.asarray(schedule(jnp.float32(1.0)), jnp.float32)
        return ScheduledState(*state, zeros, jnp.zeros(n_envs, jnp.float32), zeros, speed)

    def position(self, state: ScheduledState) -> Position:
        """Return each env's position at its next step: origin + (step - origin_step) * speed.

        :param state: the state
        """
        offset = line_offset(state.steps - state.origin_step, state.speed)
        return add_positions(state.origin_column, state.origin_fraction, offset)

    def sample(self, state: Any) -> tuple[jax.Array, Any]:
        """Return the current step of every env and advance the steps.

        :param state: the state
        :return: float32 (n_envs, n_dims) and the next state
        """
        if self.schedule is None:
            return super().sample(state)
        eps = self.values_at(state.seeds, state.steps, self.position(state))
        return eps, state._replace(steps=state.steps + 1)

    def set_progress(self, state: Any, progress_remaining: jax.Array) -> Any:
        """Take the schedule's speed at `progress_remaining` (clipped to [0, 1]) from now on.

        Each env's position so far stays: its steps at the old speed go into its origin,
        unless the speed does not change. Without a schedule the state is returned as it is.

        :param state: the state
        :param progress_remaining: a float32 scalar, 1 at the start of training, 0 at its end
        :return: the state at the new speed
        """
        schedule = self.schedule
        if schedule is None:
            return state
        progress = jnp.clip(jnp.asarray(progress_remaining, jnp.float32), 0.0, 1.0)
        speed = jnp.asarray(schedule(progress), jnp.float32)
        column, fraction = self.position(state)
        changed = speed != state.speed
        return state._replace(
            origin_column=jnp.where(changed, column, state.origin_column),
            origin_fraction=jnp.where(changed, fraction, state.origin_fraction),
            origin_step=jnp.where(changed, state.steps, state.origin_step),
            speed=speed,
        )

    def reset(self, state: Any, done: jax.Array) -> Any:
        """Restart ended episodes as `SeededNoise.reset`; with restart "never" change nothing.

        A restarted env of a schedule starts at position 0, at the current speed.

        :param state: the state
        :param done: bool (n_envs,)
        """
        if self.restart == "never":
            return state
        if self.schedule is None:
            return super().reset(state, done)
        seeded = super().reset(SeededState(state.key, state.seeds, state.steps), done)
        return ScheduledState(
            *seeded,
            jnp.where(done, 0, state.origin_column),
            jnp.where(done, 0.0, state.origin_fraction),
            jnp.where(done, 0, state.origin_step),
            state.speed,
        )
