"""RL Zoo hyperparameters of appendix C with white noise (plain PPO's, through the noisy policy).

``python -m rl_zoo3.train --algo ppo --env ENV --conf-file perlin_rl.zoo.white``
"""

from perlin_rl.zoo import zoo_hyperparams

hyperparams = zoo_hyperparams("white")
