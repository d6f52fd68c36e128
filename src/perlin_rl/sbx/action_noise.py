"""An SB3 ``ActionNoise`` backed by a perlin-rl noise process, for sbx's TD3 and DDPG.

Vectorised over the envs; SB3's collection loop (which sbx keeps) resets each env's stream.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.noise import ActionNoise, VectorizedActionNoise

from perlin_rl.noise import NoiseProcess
from perlin_rl.noise.action_noise import DEFAULT_SIGMA, ScaledProcessSteps, check_action_sigma
from perlin_rl.sbx.streams import NoiseStreams


class ProcessActionNoise(ScaledProcessSteps, VectorizedActionNoise):
    """Action noise ``sigma * eps`` with eps one step of a noise process, one row per env.

    TD3 and DDPG add it to the deterministic action in the scaled action space [-1, 1] and clip,
    so ``sigma`` is the exploration std as a fraction of half the action range (0.1 is the
    usual value). After each step SB3's loop calls ``reset(indices=[i])`` for every env ``i``
    whose episode ended (``reset()`` when there is a single env). It is a
    ``VectorizedActionNoise`` so that SB3 does not wrap it in one copy per env. The model's
    ``save`` pickles it as plain data (a JSON string of the process's state), rebuilt and
    checked on load.

    :param process: the noise, of shape ``(n_envs, action_dim)``
    :param sigma: std of the noise, a positive number or one per action dimension
    """

    progress_callback = "perlin_rl.sbx.NoiseProgressCallback"

    def __init__(self, process: NoiseProcess, sigma: float | np.ndarray = DEFAULT_SIGMA) -> None:
        # VectorizedActionNoise.__init__ would deep-copy a per-env base noise; there is none.
        ActionNoise.__init__(self)
        self.sigma = check_action_sigma(process, sigma)
        self.streams = NoiseStreams(process, None, process.shape[1], 0)

    @property
    def process(self) -> NoiseProcess:
        """The noise process, one row per env."""
        assert self.streams.training is not None
        return self.streams.training

    def __getstate__(self) -> dict[str, Any]:
        return {"streams": self.streams, "sigma": self.sigma.tolist()}

    def __setstate__(self, data: dict[str, Any]) -> None:
        ActionNoise.__init__(self)
        self.streams = data["streams"]
        if not isinstance(self.streams, NoiseStreams) or self.streams.training is None:
            raise ValueError("the saved action noise holds no noise process")
        self.sigma = np.asarray(data["sigma"], dtype=np.float32)

    def __repr__(self) -> str:
        return f"ProcessActionNoise({self.process!r}, sigma={self.sigma.tolist()})"
