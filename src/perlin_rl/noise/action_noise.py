"""The framework-free body of the drop-ins' action noises: ``sigma`` times a process's steps.

``perlin_rl.sb3`` and ``perlin_rl.sbx`` each wrap it in SB3's ``VectorizedActionNoise``.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from perlin_rl.noise.base import NoiseProcess
from perlin_rl.noise.streams import ProgressTarget

# SB3 zoo's usual exploration std for TD3/DDPG, in the scaled action space [-1, 1].
DEFAULT_SIGMA = 0.1


def check_action_sigma(process: NoiseProcess, sigma: float | np.ndarray) -> np.ndarray:
    """Check an action noise's process (one row per env) and its std ``sigma``.

    :param process: the noise, of shape ``(n_envs, action_dim)``
    :param sigma: std of the noise, a positive number or one per action dimension
    :return: ``sigma`` as float32
    :raises ValueError: naming the bad value
    """
    if len(process.shape) != 2:
        raise ValueError(
            f"the noise process has shape {process.shape}; it must be (n_envs, action_dim)"
        )
    sigma_array = np.asarray(sigma, dtype=np.float32)
    if sigma_array.ndim > 1 or (sigma_array.ndim == 1 and sigma_array.size != process.shape[1]):
        raise ValueError(
            f"sigma must be a number or one value per action dimension ({process.shape[1]}), "
            f"got {sigma!r}"
        )
    if not (np.all(np.isfinite(sigma_array)) and np.all(sigma_array > 0)):
        raise ValueError(f"sigma must be finite and > 0, got {sigma!r}")
    return sigma_array


class ScaledProcessSteps(ProgressTarget):
    """Steps ``sigma * eps`` of ``process`` (one row per env) and restarts of its rows.

    A mixin: the class it is mixed into sets ``process`` (shape ``(n_envs, action_dim)``) and
    ``sigma`` (float32, from ``check_action_sigma``). A process with a k_speed schedule takes
    the training's progress from the framework's ``NoiseProgressCallback``.
    """

    process: NoiseProcess
    sigma: np.ndarray

    @property
    def n_envs(self) -> int:
        """Number of env streams."""
        return self.process.shape[0]

    def progress_processes(self) -> list[NoiseProcess]:
        """Return the process."""
        return [self.process]

    def __call__(self) -> np.ndarray:
        """Return the next noise step, float32 of shape ``(n_envs, action_dim)``.

        :raises ValueError: if the process has a schedule and no progress callback is attached
        """
        self.check_progress_source(self.process)
        return self.sigma * self.process.sample()

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Restart the streams of the envs named (all if None), at their episode ends.

        :param indices: env indices, or None for every env
        """
        self.process.reset(indices)
