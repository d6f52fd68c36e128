"""Exploration noises: n-D Perlin noise, the Perlin process and every baseline noise.

Build any of them by name with `make_noise(kind, shape, seed, **params)`; see `NOISE_KINDS`.
"""

from perlin_rl.noise.base import NoiseProcess
from perlin_rl.noise.perlin import perlin
from perlin_rl.noise.registry import (
    EXPLORATIONS,
    GSDE,
    NOISE_KINDS,
    check_exploration,
    exploration_params,
    make_noise,
)

__all__ = [
    "EXPLORATIONS",
    "GSDE",
    "NOISE_KINDS",
    "NoiseProcess",
    "check_exploration",
    "exploration_params",
    "make_noise",
    "perlin",
]
