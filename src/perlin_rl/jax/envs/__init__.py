"""Environments in JAX (gymnax's interface), checked step for step against their gymnasium twins."""

from perlin_rl.jax.envs.mountain_car import MountainCarContinuous
from perlin_rl.jax.envs.registry import (
    JAX_ENV_IDS,
    jax_env_kwargs,
    jax_gym_id,
    make_jax_env,
    physics_of,
)

__all__ = [
    "JAX_ENV_IDS",
    "MountainCarContinuous",
    "jax_env_kwargs",
    "jax_gym_id",
    "make_jax_env",
    "physics_of",
]
