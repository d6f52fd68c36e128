"""Drop-in exploration noise for Stable-Baselines3: PPO, A2C, TRPO, SAC, TD3 and DDPG.

Importing it changes nothing in SB3: ``attach_noise_resets(model)`` (which ``make_model`` calls)
wraps a model's training env so each env's noise restarts at its episode end, and
``NoiseProgressCallback`` gives a k_speed schedule the training's progress.
It needs the `sb3` extra: `pip install "perlin-rl[sb3]"`.
"""

from perlin_rl.extras import extra_needed
from perlin_rl.silencers import import_gym_quietly

import_gym_quietly()
with extra_needed("perlin_rl.sb3", "sb3"):
    from perlin_rl.sb3.action_noise import ProcessActionNoise
    from perlin_rl.sb3.callbacks import (
        MSJ_KEY,
        STD_KEY,
        AttachNoiseResets,
        ExplorationLogCallback,
        NoiseProgressCallback,
        exploration_std,
    )
    from perlin_rl.sb3.distributions import (
        NoisyDiagGaussianDistribution,
        NoisySquashedDiagGaussianDistribution,
    )
    from perlin_rl.sb3.factory import ALGOS, make_model
    from perlin_rl.sb3.loading import UntrustedEntryError, load_model
    from perlin_rl.sb3.policies import NoisyActorCriticPolicy, NoisySACPolicy
    from perlin_rl.sb3.streams import NoiseStreams
    from perlin_rl.sb3.vec_env import NoiseResetVecEnv, attach_noise_resets

__all__ = [
    "ALGOS",
    "MSJ_KEY",
    "STD_KEY",
    "AttachNoiseResets",
    "ExplorationLogCallback",
    "NoiseProgressCallback",
    "NoiseResetVecEnv",
    "NoiseStreams",
    "NoisyActorCriticPolicy",
    "NoisyDiagGaussianDistribution",
    "NoisySACPolicy",
    "NoisySquashedDiagGaussianDistribution",
    "ProcessActionNoise",
    "UntrustedEntryError",
    "attach_noise_resets",
    "exploration_std",
    "load_model",
    "make_model",
]
