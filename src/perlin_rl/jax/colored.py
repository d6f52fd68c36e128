"""Colored (1/f^beta) noise in JAX: pink, half-beta and any beta, one sequence per episode.

Sequences are drawn as `colorednoise.powerlaw_psd_gaussian` draws them (random Fourier
coefficients, inverse FFT) and scaled to unit variance like `perlin_rl.noise.ColoredNoise`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax.base import JaxNoise
from perlin_rl.noise.base import check_int_at_least
from perlin_rl.noise.colored import DEFAULT_SEQ_LEN, colorednoise_variance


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
    """Gaussian noise with power spectral density 1/f^beta and E[x^2] = 1 at every step.

    A sequence is renewed lazily: `reset` marks an env's sequence used up, and the next
    `sample` draws new sequences for the marked envs (one FFT per step, not two).

    :param n_dims: the number of action dimensions
    :param beta: the spectral exponent (>= 0); 1 is pink noise
    :param seq_len: the sequence length (>= 2); set it to the episode horizon
    """

    kind = "colored"
    beta: float = 1.0
    seq_len: int = DEFAULT_SEQ_LEN

    def __post_init__(self) -> None:
        if not 0.0 <= self.beta < math.inf:
            raise ValueError(f"beta must be a finite number >= 0, got {self.beta!r}")
        check_int_at_least(self.seq_len, "seq_len", 2)

    def draw(self, key: jax.Array, n_envs: int) -> jax.Array:
        """Draw fresh unit-variance sequences, float32 (n_envs, seq_len, n_dims).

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
        unit = 1.0 / (sigma * math.sqrt(colorednoise_variance(self.beta, n)))
        series = jnp.fft.irfft(spectrum, n=n, axis=-1) * jnp.float32(unit)
        return jnp.swapaxes(series, 1, 2).astype(jnp.float32)

    def init(self, key: jax.Array, n_envs: int) -> ColoredState:
        """Draw one sequence per env and dimension; see `JaxNoise.init`."""
        key, draw = jax.random.split(key)
        return ColoredState(key, self.draw(draw, n_envs), jnp.zeros(n_envs, jnp.int32))

    def sample(self, state: ColoredState) -> tuple[jax.Array, ColoredState]:
        """Renew used-up sequences, then return each env's next step; see `JaxNoise.sample`."""
        key, draw = jax.random.split(state.key)
        n_envs = state.steps.shape[0]
        used_up = state.steps >= self.seq_len
        sequences = jnp.where(used_up[:, None, None], self.draw(draw, n_envs), state.sequences)
        steps = jnp.where(used_up, 0, state.steps)
        eps = sequences[jnp.arange(n_envs), steps]
        return eps, ColoredState(key, sequences, steps + 1)

    def reset(self, state: ColoredState, done: jax.Array) -> ColoredState:
        """Mark the sequences of ended episodes used up; see `JaxNoise.reset`."""
        return state._replace(steps=jnp.where(done, self.seq_len, state.steps))


@dataclass(frozen=True)
class PinkNoise(ColoredNoise):
    """Pink noise, beta = 1: the colored-noise baseline of the paper.

    :param n_dims: the number of action dimensions
    :param beta: fixed at 1
    :param seq_len: the sequence length; set it to the episode horizon
    """

    kind = "pink"
    beta: float = 1.0


@dataclass(frozen=True)
class HalfBetaNoise(ColoredNoise):
    """Colored noise with beta = 0.5, between white and pink.

    :param n_dims: the number of action dimensions
    :param beta: fixed at 0.5
    :param seq_len: the sequence length; set it to the episode horizon
    """

    kind = "halfbeta"
    beta: float = 0.5
