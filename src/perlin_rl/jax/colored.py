"""Colored (1/f^beta) noise in JAX: pink, half-beta and any beta, one sequence per episode.

Sequences are drawn as `colorednoise.powerlaw_psd_gaussian` draws them (random Fourier
coefficients, inverse FFT) and scaled like `perlin_rl.noise.ColoredNoise`, with its options.

Env e's k-th sequence is a pure function of (the state's key, e, k). The sequences of the next
episodes are drawn ahead, a batch of spares per env, so the FFT runs when some env has used up
its spares, not on every step: vmapped over lanes, a per-step renewal would be a select that
runs the FFT on every step (about 100 us per lane and step for 4 envs here, several times the
rest of a PPO step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax.base import JaxNoise, any_across_lanes, check_n_envs
from perlin_rl.noise.base import DEFAULT_RESTART, check_int_at_least, check_restart
from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.colored import (
    DEFAULT_SEQ_LEN,
    DEFAULT_VARIANCE,
    VARIANCES,
    colorednoise_variance,
)

SPARE_VALUES = 2**15
"""The values per env that the spare sequences may hold (their count is 2 to 32)."""


class ColoredState(NamedTuple):
    """The state of colored noise.

    :ivar key: the PRNG key every sequence is derived from
    :ivar sequences: float32 (n_envs, seq_len, n_dims), each env's current sequence
    :ivar steps: int32 (n_envs,), the next step in each sequence
    :ivar episodes: int32 (n_envs,), the index k of each env's current sequence
    :ivar spares: float32 (n_envs, n_spares, seq_len, n_dims), sequences first_spare + j
    :ivar first_spare: int32 (n_envs,), the index of each env's first spare
    """

    key: jax.Array
    sequences: jax.Array
    steps: jax.Array
    episodes: jax.Array
    spares: jax.Array
    first_spare: jax.Array


@dataclass(frozen=True)
class ColoredNoise(JaxNoise):
    """Gaussian noise with power spectral density 1/f^beta; the parameters are numpy's.

    With restart "episode" (or at a sequence's end) an env moves to its next sequence, drawn
    ahead among its `n_spares` spares; when an env has used up its spares, every env's are
    drawn again in one FFT (on every lane at once under the lanes vmap of `train_many`, see
    `any_across_lanes`). Env e's k-th sequence depends only on the key, e and k. With restart
    "never" the sequences drawn by `init` are cycled for ever and `sample` has no FFT.

    :param n_dims: the number of action dimensions
    :param beta: the spectral exponent (>= 0); 1 is pink noise
    :param seq_len: the sequence length (>= 2); set it to the episode horizon
    :param restart: "episode" (a reset, or the end of a sequence, draws a new one) or "never"
        (the published code: one sequence per env and dimension drawn at init and cycled)
    :param variance: "unit" (E[x^2] = 1) or "colorednoise" (the package's own scale, as the
        published code uses it: `colorednoise_variance(beta, seq_len)`)
    """

    kind = "colored"
    beta: float = 1.0
    seq_len: int = DEFAULT_SEQ_LEN
    restart: str = DEFAULT_RESTART
    variance: str = DEFAULT_VARIANCE

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 <= self.beta < math.inf:
            raise ValueError(f"beta must be a finite number >= 0, got {self.beta!r}")
        check_int_at_least(self.seq_len, "seq_len", 2)
        check_restart(self.restart)
        check_choice("variance", self.variance, VARIANCES)

    @property
    def n_spares(self) -> int:
        """The sequences drawn ahead per env (0 with restart "never")."""
        if self.restart == "never":
            return 0
        return max(2, min(32, SPARE_VALUES // (self.seq_len * self.n_dims)))

    def draw(self, key: jax.Array, n: int) -> jax.Array:
        """Draw `n` fresh sequences at the process's variance, float32 (n, seq_len, n_dims).

        :param key: a PRNG key
        :param n: the number of sequences per dimension
        """
        n_steps = self.seq_len
        freqs = np.fft.rfftfreq(n_steps)
        freqs[0] = freqs[1]
        scale = freqs ** (-self.beta / 2)
        weights = scale[1:].copy()
        weights[-1] *= (1 + n_steps % 2) / 2
        sigma = 2 * math.sqrt(float(np.sum(weights**2))) / n_steps
        real_scale, imag_scale = scale.copy(), scale.copy()
        # The DC term, and the Nyquist term of an even length, are real with a doubled variance.
        real_scale[0] *= math.sqrt(2)
        imag_scale[0] = 0.0
        if n_steps % 2 == 0:
            real_scale[-1] *= math.sqrt(2)
            imag_scale[-1] = 0.0
        shape = (n, self.n_dims, freqs.size)
        real, imag = jax.random.normal(key, (2, *shape), jnp.float32)
        spectrum = real * jnp.float32(real_scale) + 1j * (imag * jnp.float32(imag_scale))
        unit = 1.0 / sigma
        if self.variance == "unit":
            unit /= math.sqrt(colorednoise_variance(self.beta, n_steps))
        series = jnp.fft.irfft(spectrum, n=n_steps, axis=-1) * jnp.float32(unit)
        return jnp.swapaxes(series, 1, 2).astype(jnp.float32)

    def sequences_of(self, key: jax.Array, first: jax.Array, count: int) -> jax.Array:
        """Return env e's sequences first[e] .. first[e] + count - 1, (n_envs, count, ...).

        :param key: the state's key
        :param first: int32 (n_envs,), each env's first sequence index
        :param count: sequences per env
        """
        env_keys = jax.vmap(lambda e: jax.random.fold_in(key, e))(jnp.arange(first.shape[0]))
        index = first[:, None] + jnp.arange(count, dtype=jnp.int32)[None, :]
        keys = jax.vmap(jax.vmap(jax.random.fold_in, in_axes=(None, 0)))(env_keys, index)
        return jax.vmap(jax.vmap(lambda k: self.draw(k, 1)[0]))(keys)

    def init(self, key: jax.Array, n_envs: int) -> ColoredState:
        """Draw each env's first sequence and its spares; see `JaxNoise.init`."""
        check_n_envs(n_envs)
        zero = jnp.zeros(n_envs, jnp.int32)
        drawn = self.sequences_of(key, zero, 1 + self.n_spares)
        return ColoredState(key, drawn[:, 0], zero, zero, drawn[:, 1:], zero + 1)

    def sample(self, state: ColoredState) -> tuple[jax.Array, ColoredState]:
        """Move envs whose sequence is used up to their next one, then return each env's step.

        With restart "never" a used-up sequence starts over. See `JaxNoise.sample`.
        """
        n_envs = state.steps.shape[0]
        used_up = state.steps >= self.seq_len
        sequences, episodes = state.sequences, state.episodes
        spares, first_spare = state.spares, state.first_spare
        if self.restart != "never":
            episodes = episodes + used_up
            short = used_up & (episodes - first_spare >= self.n_spares)
            spares, first_spare = jax.lax.cond(
                any_across_lanes(short),
                lambda: (
                    self.sequences_of(state.key, state.episodes + 1, self.n_spares),
                    state.episodes + 1,
                ),
                lambda: (spares, first_spare),
            )
            slot = jnp.clip(episodes - first_spare, 0, self.n_spares - 1)
            sequences = jnp.where(
                used_up[:, None, None], spares[jnp.arange(n_envs), slot], sequences
            )
        steps = jnp.where(used_up, 0, state.steps)
        eps = sequences[jnp.arange(n_envs), steps]
        return eps, ColoredState(state.key, sequences, steps + 1, episodes, spares, first_spare)

    def reset(self, state: ColoredState, done: jax.Array) -> ColoredState:
        """Mark the sequences of ended episodes used up (unless restart is "never").

        See `JaxNoise.reset`.
        """
        if self.restart == "never":
            return state
        return state._replace(steps=jnp.where(done, self.seq_len, state.steps))


@dataclass(frozen=True)
class FixedBetaNoise(ColoredNoise):
    """Colored noise whose exponent is its kind's, not a parameter (``beta`` is not an argument).

    :param n_dims: the number of action dimensions
    :param seq_len: the sequence length; set it to the episode horizon
    :param restart: "episode" or "never" (see ColoredNoise)
    :param variance: "unit" or "colorednoise" (see ColoredNoise)
    """


@dataclass(frozen=True)
class PinkNoise(FixedBetaNoise):
    """Pink noise, beta = 1: the colored-noise baseline of the paper.

    Parameters: those of ``FixedBetaNoise``.
    """

    kind = "pink"
    beta: float = field(default=1.0, init=False)


@dataclass(frozen=True)
class HalfBetaNoise(FixedBetaNoise):
    """Colored noise with beta = 0.5, between white and pink.

    Parameters: those of ``FixedBetaNoise``.
    """

    kind = "halfbeta"
    beta: float = field(default=0.5, init=False)
