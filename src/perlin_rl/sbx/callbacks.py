"""``NoiseProgressCallback`` for sbx: the training's progress, which a k_speed schedule follows.

sbx keeps SB3's ``learn`` and its callbacks, so this is SB3's callback over sbx's noise holders.
"""

from __future__ import annotations

from stable_baselines3.common.callbacks import BaseCallback

from perlin_rl.noise.streams import ProgressFollowing


class NoiseProgressCallback(ProgressFollowing, BaseCallback):
    """Tell an sbx model's noise SB3's progress_remaining at each rollout's start.

    Pass it to ``learn`` (``model.learn(n, callback=NoiseProgressCallback())``) when a Perlin
    kind's ``k_speed`` is a schedule (``"lin_0.05_0.33"``, a callable of progress_remaining);
    without it the first training sample raises a ValueError naming it. At each rollout's
    start (every ``train_freq`` steps for SAC, TD3 and DDPG) it computes SB3's
    ``1 - num_timesteps / total_timesteps`` (``total_timesteps`` from ``learn``'s locals) and
    hands it to the noisy policy's streams or to the ``ProcessActionNoise``; other models are
    left alone.
    """
