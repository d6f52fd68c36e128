"""Drop-in exploration noise for sbx (Stable-Baselines in JAX): PPO, SAC, TD3 and DDPG.

Importing it changes nothing in sbx. It needs the `sbx` extra: `pip install "perlin-rl[sbx]"`.
"""

from perlin_rl.extras import extra_needed
from perlin_rl.silencers import import_gym_quietly

import_gym_quietly()
with extra_needed("perlin_rl.sbx", "sbx"):
    from perlin_rl.sbx.action_noise import ProcessActionNoise
    from perlin_rl.sbx.callbacks import NoiseProgressCallback
    from perlin_rl.sbx.factory import ALGOS, make_model
    from perlin_rl.sbx.policies import NoisyPPOPolicy, NoisySACPolicy
    from perlin_rl.sbx.streams import NoiseStreams
    from perlin_rl.sbx.vec_env import NoiseResetVecEnv, attach_noise_resets

__all__ = [
    "ALGOS",
    "NoiseProgressCallback",
    "NoiseResetVecEnv",
    "NoiseStreams",
    "NoisyPPOPolicy",
    "NoisySACPolicy",
    "ProcessActionNoise",
    "attach_noise_resets",
    "make_model",
]
