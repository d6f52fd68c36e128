"""How a noisy policy parameterises its std: the names, and the published softplus's constants.

Framework-free, so that the SB3 policies (`perlin_rl.sb3`) and the JAX actor
(`perlin_rl.jax.ppo.networks`) share them without one importing the other's framework.
"""

from __future__ import annotations

from perlin_rl.noise.choices import check_choice

# How a noisy policy parameterises its std: "sb3" as SB3 does for the algorithm (PPO, A2C,
# TRPO: one learned log_std per action dim; SAC: a linear log-std head clamped to [-20, 2]);
# "softplus" as the published code's default (CONT_DIAG): per state, see
# `perlin_rl.sb3.distributions.SoftplusStd`.
STD_PARAMETERISATIONS = ("sb3", "softplus")
# The published StdNet's softplus: beta 10, linear above beta * x = 2, i.e. for std > 0.2.
SOFTPLUS_BETA = 10.0
SOFTPLUS_THRESHOLD = 2.0
# The floor added to the softplus std, which keeps its log finite.
SOFTPLUS_EPSILON = 1e-6


def check_std(std: object) -> str:
    """Return ``std`` if it names a std parameterisation, else raise ValueError.

    :param std: the candidate name
    :return: the name
    """
    return check_choice("std", std, STD_PARAMETERISATIONS)
