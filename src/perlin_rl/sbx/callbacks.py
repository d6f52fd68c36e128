"""``NoiseProgressCallback`` for sbx: the training's progress, which a k_speed schedule follows.

sbx keeps SB3's ``learn`` and its callbacks, so this is SB3's callback over sbx's noise holders.
"""

from __future__ import annotations

from stable_baselines3.common.callbacks import BaseCallback

from perlin_rl.noise.schedules import training_progress
from perlin_rl.noise.streams import ProgressTarget, progress_targets


class NoiseProgressCallback(BaseCallback):
    """Tell an sbx model's noise SB3's progress_remaining at each rollout's start.

    Pass it to ``learn`` (``model.learn(n, callback=NoiseProgressCallback())``) when a Perlin
    kind's ``k_speed`` is a schedule (``"lin_0.05_0.33"``, a callable of progress_remaining);
    without it the first training sample raises a ValueError naming it. At each rollout's
    start (every ``train_freq`` steps for SAC, TD3 and DDPG) it computes SB3's
    ``1 - num_timesteps / total_timesteps`` (``total_timesteps`` from ``learn``'s locals) and
    hands it to the noisy policy's streams or to the ``ProcessActionNoise``; other models are
    left alone.
    """

    def __init__(self) -> None:
        super().__init__()
        self._total = 1
        self._targets: list[ProgressTarget] = []

    def _on_training_start(self) -> None:
        self._total = int(self.locals["total_timesteps"])
        streams = getattr(self.model.policy, "noise_streams", None)
        self._targets = progress_targets(streams, self.model.action_noise)
        for target in self._targets:
            target.attach_progress(self)

    def _on_rollout_start(self) -> None:
        progress = training_progress(self.model.num_timesteps, self._total)
        for target in self._targets:
            target.set_progress(progress)

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        for target in self._targets:
            target.detach_progress(self)
