"""A many-seed PPO in JAX: rejax's PPO with our noises and SB3's update, vmapped over lanes."""

from perlin_rl.jax.ppo.trainer import ManyRuns, ppo_settings, train_many

__all__ = ["ManyRuns", "ppo_settings", "train_many"]
