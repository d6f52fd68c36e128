"""An SB3 ``ActionNoise`` backed by a perlin-rl noise process, for TD3 and DDPG.

Vectorised over the envs of the VecEnv; SB3 itself resets each env's stream at its episode end.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.noise import ActionNoise, VectorizedActionNoise

from perlin_rl.noise import NoiseProcess
from perlin_rl.noise.action_noise import DEFAULT_SIGMA, ScaledProcessSteps, check_action_sigma


class ProcessActionNoise(ScaledProcessSteps, VectorizedActionNoise):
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

    progress_callback = "perlin_rl.sb3.NoiseProgressCallback"

    def __init__(self, process: NoiseProcess, sigma: float | np.ndarray = DEFAULT_SIGMA) -> None:
        # VectorizedActionNoise.__init__ would deep-copy a per-env base noise; there is none.
        ActionNoise.__init__(self)
        self.sigma = check_action_sigma(process, sigma)
        self.process = process

    def __repr__(self) -> str:
        return f"ProcessActionNoise({self.process!r}, sigma={self.sigma.tolist()})"
