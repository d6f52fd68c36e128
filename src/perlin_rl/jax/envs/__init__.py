"""Environments in JAX (gymnax's interface), checked step for step against their gymnasium twins."""

from perlin_rl.jax.envs.mountain_car import MountainCarContinuous, make_jax_env

__all__ = ["MountainCarContinuous", "make_jax_env"]
