"""Ornstein-Uhlenbeck noise, the classic correlated exploration of DDPG, at unit variance.

Discretised exactly, so every step is N(0, 1) when started from the stationary law.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from perlin_rl.noise.base import NoiseProcess, check_positive


class OUNoise(NoiseProcess):
    """Mean-reverting noise x_{t+1} = a x_t + sqrt(1 - a^2) w_t with a = exp(-theta dt).

    This is the exact discretisation of dx = -theta x dt + sqrt(2 theta) dW, whose stationary
    std is 1. Each episode starts from the stationary law N(0, 1), so the marginal is N(0, 1)
    at every step (SB3's OrnsteinUhlenbeckActionNoise starts from 0 instead). The lag-1
    autocorrelation is a.

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator (None = fresh entropy)
    :param theta: the mean-reversion rate (> 0); SB3's default 0.15
    :param dt: the time step (> 0); SB3's default 0.01
    """

    kind = "ou"

    def __init__(
        self,
        shape: int | tuple[int, ...],
        seed: int | None = None,
        theta: float = 0.15,
        dt: float = 1e-2,
    ) -> None:
        super().__init__(shape, seed)
        self._theta = check_positive(theta, "theta")
        self._dt = check_positive(dt, "dt")
        self._decay = math.exp(-self._theta * self._dt)
        self._kick = math.sqrt(-math.expm1(-2 * self._theta * self._dt))
        self._state = self._rng.standard_normal(self._shape)

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""
        return {"theta": self._theta, "dt": self._dt}

    def sample(self) -> np.ndarray:
        """Return the current step of every env and advance the process.

        :return: float32 array of `shape`
        """
        out = self._state.astype(np.float32)
        self._state *= self._decay
        self._state += self._kick * self._rng.standard_normal(self._shape)
        return out

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Redraw the envs named from the stationary law N(0, 1); the others are untouched.

        :param indices: env indices along the first axis, or None for every env
        """
        envs = self._env_indices(indices)
        if len(self._shape) == 1:
            if envs.size:
                self._state = self._rng.standard_normal(self._shape)
            return
        self._state[envs] = self._rng.standard_normal((envs.size, *self._shape[1:]))

    def _get_state(self) -> dict[str, Any]:
        return {"x": self._state.copy()}

    def _set_state(self, state: dict[str, Any]) -> None:
        x = np.asarray(state["x"], dtype=np.float64)
        if x.shape != self._shape:
            raise ValueError(
                f"state_dict has x of shape {x.shape}; this process needs {self._shape}"
            )
        self._state = x.copy()
