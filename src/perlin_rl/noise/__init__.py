"""Exploration noises: n-D Perlin noise, the Perlin process and every baseline noise.

Build any of them by name with `make_noise(kind, shape, seed, **params)`; see `NOISE_KINDS`.
"""

from perlin_rl.noise.base import NoiseProcess
from perlin_rl.noise.perlin import perlin
from perlin_rl.noise.registry import NOISE_KINDS, make_noise

__all__ = ["NOISE_KINDS", "NoiseProcess", "make_noise", "perlin"]
