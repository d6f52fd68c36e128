"""RL Zoo hyperparameters of appendix C with SB3's gSDE.

``python -m rl_zoo3.train --algo ppo --env ENV --conf-file perlin_rl.zoo.gsde``
"""

from perlin_rl.zoo import zoo_hyperparams

hyperparams = zoo_hyperparams("gsde")
