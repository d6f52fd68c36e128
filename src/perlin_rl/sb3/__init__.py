"""Drop-in exploration noise for Stable-Baselines3: PPO, A2C, TRPO, SAC, TD3 and DDPG.

Importing this package installs the learn hook that resets each env's noise at its episode end.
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
        CollectionWindowCallback,
        NoiseStreamCallback,
        exploration_std,
    )
    from perlin_rl.sb3.distributions import (
        NoisyDiagGaussianDistribution,
        NoisySquashedDiagGaussianDistribution,
    )
    from perlin_rl.sb3.factory import ALGOS, make_model
    from perlin_rl.sb3.learn_hook import install_learn_hook
    from perlin_rl.sb3.policies import NoisyActorCriticPolicy, NoisySACPolicy
    from perlin_rl.sb3.smoothness import RunningJerk
    from perlin_rl.sb3.streams import NoiseStreams

install_learn_hook()

__all__ = [
    "ALGOS",
    "MSJ_KEY",
    "STD_KEY",
    "CollectionWindowCallback",
    "NoiseStreamCallback",
    "NoiseStreams",
    "NoisyActorCriticPolicy",
    "NoisyDiagGaussianDistribution",
    "NoisySACPolicy",
    "NoisySquashedDiagGaussianDistribution",
    "ProcessActionNoise",
    "RunningJerk",
    "exploration_std",
    "install_learn_hook",
    "make_model",
]
