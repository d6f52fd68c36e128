"""RL Zoo hyperparameters of appendix C with HalfBeta noise.

``python -m rl_zoo3.train --algo ppo --env ENV --conf-file perlin_rl.zoo.halfbeta``
"""

from perlin_rl.zoo import zoo_hyperparams

hyperparams = zoo_hyperparams("halfbeta")
