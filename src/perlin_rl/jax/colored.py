"""Colored (1/f^beta) noise in JAX: pink, half-beta and any beta, one sequence per episode.

Sequences are drawn as `colorednoise.powerlaw_psd_gaussian` draws them (random Fourier
coefficients, inverse FFT) and scaled like `perlin_rl.noise.ColoredNoise`, with its options.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax.base import JaxNoise
from perlin_rl.noise.base import DEFAULT_RESTART, check_int_at_least, check_restart
from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.colored import (
    DEFAULT_SEQ_LEN,
    DEFAULT_VARIANCE,
    VARIANCES,
    colorednoise_variance,
)


class ColoredState(NamedTuple):
    """The state of colored noise.

    :ivar key: the PRNG key of the next sequences
    :ivar sequences: float32 (n_envs, seq_len, n_dims), each env's current sequence
    :ivar steps: int32 (n_envs,), the next step in each sequence
    """

    key: jax.Array
    sequences: jax.Array
    steps: jax.Array


@dataclass(frozen=True)
class ColoredNoise(JaxNoise):
    """Gaussian noise with power spectral density 1/f^beta; the parameters are numpy's.

    With restart "episode" a sequence is renewed lazily: `reset` marks an env's sequence used
    up, and the next `sample` draws new sequences for the marked envs (one FFT for all envs,
    skipped on steps where none is used up unless the predicate is batched by vmap). With
    restart "never" the sequences drawn by `init` are cycled for ever and `sample` has no FFT.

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
        if not 0.0 <= self.beta < math.inf:
            raise ValueError(f"beta must be a finite number >= 0, got {self.beta!r}")
        check_int_at_least(self.seq_len, "seq_len", 2)
        check_restart(self.restart)
        check_choice("variance", self.variance, VARIANCES)

    def draw(self, key: jax.Array, n_envs: int) -> jax.Array:
        """Draw fresh sequences at the process's variance, float32 (n_envs, seq_len, n_dims).

        :param key: a PRNG key
        :param n_envs: the number of sequences per dimension
        """
        n = self.seq_len
        freqs = np.fft.rfftfreq(n)
        freqs[0] = freqs[1]
        scale = freqs ** (-self.beta / 2)
        weights = scale[1:].copy()
        weights[-1] *= (1 + n % 2) / 2
        sigma = 2 * math.sqrt(float(np.sum(weights**2))) / n
        real_scale, imag_scale = scale.copy(), scale.copy()
        # The DC term, and the Nyquist term of an even length, are real with a doubled variance.
        real_scale[0] *= math.sqrt(2)
        imag_scale[0] = 0.0
        if n % 2 == 0:
            real_scale[-1] *= math.sqrt(2)
            imag_scale[-1] = 0.0
        shape = (n_envs, self.n_dims, freqs.size)
        real, imag = jax.random.normal(key, (2, *shape), jnp.float32)
        spectrum = real * jnp.float32(real_scale) + 1j * (imag * jnp.float32(imag_scale))
        unit = 1.0 / sigma
        if self.variance == "unit":
            unit /= math.sqrt(colorednoise_variance(self.beta, n))
        series = jnp.fft.irfft(spectrum, n=n, axis=-1) * jnp.float32(unit)
        return jnp.swapaxes(series, 1, 2).astype(jnp.float32)

    def init(self, key: jax.Array, n_envs: int) -> ColoredState:
        """Draw one sequence per env and dimension; see `JaxNoise.init`."""
        key, draw = jax.random.split(key)
        return ColoredState(key, self.draw(draw, n_envs), jnp.zeros(n_envs, jnp.int32))

    def sample(self, state: ColoredState) -> tuple[jax.Array, ColoredState]:
        """Renew (or cycle) used-up sequences, then return each env's next step.

        See `JaxNoise.sample`.
        """
        n_envs = state.steps.shape[0]
        used_up = state.steps >= self.seq_len
        key, sequences = state.key, state.sequences
        if self.restart != "never":
            key, draw = jax.random.split(key)
            sequences = jax.lax.cond(
                jnp.any(used_up),
                lambda: jnp.where(used_up[:, None, None], self.draw(draw, n_envs), sequences),
                lambda: sequences,
            )
        steps = jnp.where(used_up, 0, state.steps)
        eps = sequences[jnp.arange(n_envs), steps]
        return eps, ColoredState(key, sequences, steps + 1)

    def reset(self, state: ColoredState, done: jax.Array) -> ColoredState:
        """Mark the sequences of ended episodes used up (unless restart is "never").

        See `JaxNoise.reset`.
        """
        if self.restart == "never":
            return state
        return state._replace(steps=jnp.where(done, self.seq_len, state.steps))


@dataclass(frozen=True)
class PinkNoise(ColoredNoise):
    """Pink noise, beta = 1: the colored-noise baseline of the paper.

    :param n_dims: the number of action dimensions
    :param beta: fixed at 1
    :param seq_len: the sequence length; set it to the episode horizon
    :param restart: "episode" or "never" (see ColoredNoise)
    :param variance: "unit" or "colorednoise" (see ColoredNoise)
    """

    kind = "pink"
    beta: float = 1.0


@dataclass(frozen=True)
class HalfBetaNoise(ColoredNoise):
    """Colored noise with beta = 0.5, between white and pink.

    :param n_dims: the number of action dimensions
    :param beta: fixed at 0.5
    :param seq_len: the sequence length; set it to the episode horizon
    :param restart: "episode" or "never" (see ColoredNoise)
    :param variance: "unit" or "colorednoise" (see ColoredNoise)
    """

    kind = "halfbeta"
    beta: float = 0.5
