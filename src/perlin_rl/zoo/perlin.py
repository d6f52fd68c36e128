"""RL Zoo hyperparameters of appendix C with Perlin noise (k_speed of the table).

``python -m rl_zoo3.train --algo ppo --env ENV --conf-file perlin_rl.zoo.perlin``
"""

from perlin_rl.zoo import zoo_hyperparams

hyperparams = zoo_hyperparams("perlin")
