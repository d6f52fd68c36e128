"""Perlin noise and every baseline noise for JAX, and a PPO that vmaps over seeds and noises.

The PPO also has SB3's gSDE, as a program of its own (`perlin_rl.jax.ppo.gsde`).

The noises need the extra `perlin-rl[jax]` (jax only), the PPO `perlin-rl[jax-trainer]`; nothing
else in the package imports them.
"""

from perlin_rl.jax.base import JaxNoise
from perlin_rl.jax.colored import ColoredNoise, HalfBetaNoise, PinkNoise
from perlin_rl.jax.compositions import DirtyPerlinNoise, HarmonicPerlinNoise
from perlin_rl.jax.hashing import U64
from perlin_rl.jax.ou import OUNoise
from perlin_rl.jax.perlin_process import PerlinNoise
from perlin_rl.jax.registry import JAX_EXPLORATIONS, JAX_NOISE_KINDS, NoiseSwitch, make_jax_noise
from perlin_rl.jax.white import WhiteNoise

__all__ = [
    "JAX_EXPLORATIONS",
    "JAX_NOISE_KINDS",
    "U64",
    "ColoredNoise",
    "DirtyPerlinNoise",
    "HalfBetaNoise",
    "HarmonicPerlinNoise",
    "JaxNoise",
    "NoiseSwitch",
    "OUNoise",
    "PerlinNoise",
    "PinkNoise",
    "WhiteNoise",
    "make_jax_noise",
]
