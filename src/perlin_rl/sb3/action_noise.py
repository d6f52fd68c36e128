"""An SB3 ``ActionNoise`` backed by a perlin-rl noise process, for TD3 and DDPG.

Vectorised over the envs of the VecEnv; SB3 itself resets each env's stream at its episode end.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from stable_baselines3.common.noise import ActionNoise, VectorizedActionNoise

from perlin_rl.noise import NoiseProcess


class ProcessActionNoise(VectorizedActionNoise):
    """Action noise ``sigma * eps`` with eps one step of a noise process, one row per env.

    TD3 and DDPG add it to the deterministic action in SB3's scaled action space [-1, 1] and
    clip; ``sigma`` is therefore the exploration std as a fraction of half the action range
    (0.1 is the usual value). After each step SB3 calls ``reset(indices=[i])`` for every env
    ``i`` whose episode ended (``reset()`` when there is a single env). It is a
    ``VectorizedActionNoise`` so that SB3 does not wrap it in one copy per env: the process
    already holds one independent stream per env.

    :param process: the noise, of shape ``(n_envs, action_dim)`` with ``n_envs`` the number of
        envs of the training VecEnv
    :param sigma: std of the noise, a positive number or one per action dimension
    """

    def __init__(self, process: NoiseProcess, sigma: float | np.ndarray = 0.1) -> None:
        # VectorizedActionNoise.__init__ would deep-copy a per-env base noise; there is none.
        ActionNoise.__init__(self)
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
        self.process = process
        self.sigma = sigma_array

    @property
    def n_envs(self) -> int:
        """Number of env streams."""
        return self.process.shape[0]

    def __call__(self) -> np.ndarray:
        """Return the next noise step, float32 of shape ``(n_envs, action_dim)``."""
        return self.sigma * self.process.sample()

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Restart the streams of the envs named (all if None), at their episode ends.

        :param indices: env indices, or None for every env
        """
        self.process.reset(indices)

    def __repr__(self) -> str:
        return f"ProcessActionNoise({self.process!r}, sigma={self.sigma.tolist()})"
