"""Colored (1/f^beta) Gaussian noise: pink (beta 1), half-beta (beta 0.5) and any beta >= 0.

Generated per env and dimension in sequences of `seq_len` steps with `colorednoise`.
"""

from __future__ import annotations

from collections.abc import Iterable
from numbers import Real
from typing import Any, ClassVar

import colorednoise
import numpy as np

from perlin_rl.noise.base import (
    DEFAULT_RESTART,
    NoiseProcess,
    check_int_at_least,
    check_restart,
)
from perlin_rl.noise.choices import check_choice

DEFAULT_SEQ_LEN = 1000
# The published code's sequence length: one sequence of 2^14 steps per env and dimension.
PUBLISHED_SEQ_LEN = 2**14
# "unit": sequences divided by their exact expected std; "colorednoise": the package's own
# scale, variance `colorednoise_variance(beta, seq_len)`: 1.052 for pink and 1.003 for
# HalfBeta at 16384 steps, 1.074 and 1.012 at 1000.
VARIANCES = ("unit", "colorednoise")
# A process holds seq_len x envs x dims float32 values, and drawing them takes about four
# times as many bytes again in colorednoise's float64 FFT. 2^20 steps is 64 published
# sequences, longer than any episode horizon; 2^27 values is 512 MiB held, about 3 GB drawn.
MAX_SEQ_LEN = 2**20
MAX_SEQUENCE_VALUES = 2**27
DEFAULT_VARIANCE = "unit"


def colorednoise_variance(beta: float, seq_len: int) -> float:
    """Return E[y_t^2] of `colorednoise.powerlaw_psd_gaussian(beta, seq_len)` (fmin = 0).

    The package scales by a sigma that leaves out the zero-frequency component it draws, so
    its variance exceeds 1: 1.07 for pink noise of 1000 steps, 1.3 for beta = 2.

    :param beta: the spectral exponent
    :param seq_len: the sequence length
    :return: the exact expected mean square of one value
    """
    freqs = np.fft.rfftfreq(seq_len)
    freqs[0] = freqs[1]
    scale2 = freqs**-beta
    nyquist = 0.25 if seq_len % 2 == 0 else 1.0
    sigma2 = 4 * (np.sum(scale2[1:-1]) + nyquist * scale2[-1])
    # Per component: DC and an even length's Nyquist term are real with variance 2 scale^2;
    # the others are complex, contributing 4 scale^2 to n^2 Var(y_t).
    drawn = 2 * scale2[0] + 4 * np.sum(scale2[1:-1]) + (2 if seq_len % 2 == 0 else 4) * scale2[-1]
    return float(drawn / sigma2)


def _check_seq_len(seq_len: object, sequences: int) -> int:
    seq_len = check_int_at_least(seq_len, "seq_len", 2)
    if seq_len > MAX_SEQ_LEN:
        raise ValueError(
            f"seq_len must be at most {MAX_SEQ_LEN:,} (2^20, longer than any episode horizon; "
            f"every step of a sequence is held in memory), got {seq_len:,}"
        )
    if seq_len * sequences > MAX_SEQUENCE_VALUES:
        raise ValueError(
            f"seq_len {seq_len:,} x {sequences:,} envs and dimensions is "
            f"{seq_len * sequences:,} values held in memory; at most {MAX_SEQUENCE_VALUES:,} "
            "(512 MiB of float32, about 3 GB while drawing): give a shorter seq_len"
        )
    return seq_len


class ColoredNoise(NoiseProcess):
    """Gaussian noise with power spectral density 1/f^beta, unit variance in expectation.

    Each env holds one sequence of `seq_len` steps per dimension; a reset of that env, or
    reaching the end of its sequence, draws a new one. beta = 0 is white noise, larger beta is
    more correlated; pink noise (beta = 1) is the baseline of Eberhard et al. (2023). The
    package's sequences are divided by their exact expected std (`colorednoise_variance`), so
    E[x^2] = 1 at every step; a single sequence still has a random mean and a variance below 1.
    The published code's baseline is `seq_len=16384, restart="never", variance="colorednoise"`.

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator (None = fresh entropy)
    :param beta: the spectral exponent (>= 0)
    :param seq_len: the sequence length (2..2^20, and seq_len x envs x dimensions at most
        2^27 values); set it to the episode horizon, since the lowest frequency in a sequence
        is 1 / seq_len
    :param restart: "episode" (a reset, or the end of a sequence, draws a new one) or "never"
        (the published code: sequences drawn once at construction and cycled; resets do
        nothing, so all envs share one step counter)
    :param variance: "unit" (E[x^2] = 1) or "colorednoise" (the package's own scale, as
        the published code uses it)
    """

    kind = "colored"

    def __init__(
        self,
        shape: int | tuple[int, ...],
        seed: int | None = None,
        beta: float = 1.0,
        seq_len: int = DEFAULT_SEQ_LEN,
        restart: str = DEFAULT_RESTART,
        variance: str = DEFAULT_VARIANCE,
    ) -> None:
        super().__init__(shape, seed)
        if isinstance(beta, bool) or not isinstance(beta, Real) or not 0.0 <= beta < np.inf:
            raise ValueError(f"beta must be a finite number >= 0, got {beta!r}")
        self._beta = float(beta)
        self._seq_len = _check_seq_len(seq_len, self._n_envs * self._n_dims)
        self._restart = check_restart(restart)
        self._variance = check_choice("variance", variance, VARIANCES)
        self._sequences = np.empty((self._seq_len, self._n_envs, self._n_dims), dtype=np.float32)
        self._steps = np.zeros(self._n_envs, dtype=np.int64)
        self._all_envs = np.arange(self._n_envs)
        self._scale = (
            1.0 / np.sqrt(colorednoise_variance(self._beta, self._seq_len))
            if self._variance == "unit"
            else 1.0
        )
        self._renew(self._all_envs)

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""
        return {"beta": self._beta, **self._sequence_params()}

    def _sequence_params(self) -> dict[str, Any]:
        # restart and variance only when set, so snapshots made before these options stay valid.
        params: dict[str, Any] = {"seq_len": self._seq_len}
        if self._restart != DEFAULT_RESTART:
            params["restart"] = self._restart
        if self._variance != DEFAULT_VARIANCE:
            params["variance"] = self._variance
        return params

    def _renew(self, envs: np.ndarray) -> None:
        sequences = colorednoise.powerlaw_psd_gaussian(
            self._beta, (envs.size, self._n_dims, self._seq_len), random_state=self._rng
        )
        self._sequences[:, envs] = np.moveaxis(sequences, -1, 0) * self._scale
        self._steps[envs] = 0
        self._after_steps_change()

    def _after_steps_change(self) -> None:
        # While every env is at the same step a sample is a plain row view (no gather).
        self._in_step = bool(np.all(self._steps == self._steps[0]))
        self._countdown = int(self._seq_len - self._steps.max())

    def sample(self) -> np.ndarray:
        """Return the next step of every env.

        :return: float32 array of `shape`
        """
        if self._countdown == 0:
            ended = np.flatnonzero(self._steps == self._seq_len)
            if self._restart == "never":
                self._steps[ended] = 0
                self._after_steps_change()
            else:
                self._renew(ended)
        if self._in_step:
            row = self._sequences[self._steps[0]]
        else:
            row = self._sequences[self._steps, self._all_envs]
        self._steps += 1
        self._countdown -= 1
        return row.reshape(self._shape)

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Draw new sequences for the envs named and restart them, unless restart is "never".

        :param indices: env indices along the first axis, or None for every env
        """
        envs = self._env_indices(indices)
        if envs.size and self._restart != "never":
            self._renew(envs)

    def _get_state(self) -> dict[str, Any]:
        return {"sequences": self._sequences.copy(), "steps": self._steps.copy()}

    def _set_state(self, state: dict[str, Any]) -> None:
        sequences = np.asarray(state["sequences"], dtype=np.float32)
        steps = np.asarray(state["steps"], dtype=np.int64)
        if sequences.shape != self._sequences.shape or steps.shape != (self._n_envs,):
            raise ValueError(
                f"state_dict has sequences of shape {sequences.shape} and steps of shape "
                f"{steps.shape}; this process needs {self._sequences.shape} and "
                f"({self._n_envs},)"
            )
        self._sequences = sequences.copy()
        self._steps = steps.copy()
        self._after_steps_change()


class FixedBetaNoise(ColoredNoise):
    """Colored noise whose exponent is its kind's (``fixed_beta``), not a parameter.

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator (None = fresh entropy)
    :param seq_len: the sequence length (>= 2); set it to the episode horizon
    :param restart: "episode" or "never" (see ColoredNoise)
    :param variance: "unit" or "colorednoise" (see ColoredNoise)
    """

    fixed_beta: ClassVar[float]

    def __init__(
        self,
        shape: int | tuple[int, ...],
        seed: int | None = None,
        seq_len: int = DEFAULT_SEQ_LEN,
        restart: str = DEFAULT_RESTART,
        variance: str = DEFAULT_VARIANCE,
    ) -> None:
        super().__init__(shape, seed, self.fixed_beta, seq_len, restart, variance)

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""
        return self._sequence_params()


class PinkNoise(FixedBetaNoise):
    """Pink noise, 1/f (beta = 1): the colored-noise baseline of the paper.

    Parameters: those of ``FixedBetaNoise``.
    """

    kind = "pink"
    fixed_beta = 1.0


class HalfBetaNoise(FixedBetaNoise):
    """Colored noise with beta = 0.5, between white and pink.

    Parameters: those of ``FixedBetaNoise``.
    """

    kind = "halfbeta"
    fixed_beta = 0.5
