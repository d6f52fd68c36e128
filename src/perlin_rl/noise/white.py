"""White noise: i.i.d. N(0, 1) at every step, the default exploration of Gaussian policies.

The baseline every smooth noise is compared against; it has no temporal state.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from perlin_rl.noise.base import NoiseProcess


class WhiteNoise(NoiseProcess):
    """Independent standard normal values for every env, dimension and step.

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator (None = fresh entropy)
    """

    kind = "white"

    @property
    def params(self) -> dict[str, Any]:
        """White noise has no parameters."""
        return {}

    def sample(self) -> np.ndarray:
        """Return a fresh N(0, 1) float32 array of `shape`."""
        return self._rng.standard_normal(self._shape, dtype=np.float32)

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Check `indices`; white noise has no episode state to restart.

        :param indices: env indices along the first axis, or None for every env
        """
        self._env_indices(indices)

    def _get_state(self) -> dict[str, Any]:
        return {}

    def _set_state(self, state: dict[str, Any]) -> None:
        pass
