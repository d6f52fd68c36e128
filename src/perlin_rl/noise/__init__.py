"""Exploration noises: n-D Perlin noise, the Perlin process and every baseline noise.

Build any of them by name with `make_noise(kind, shape, seed, **params)`; see `NOISE_KINDS`.
A Perlin kind's `k_speed` may be a schedule over training (`perlin_rl.noise.schedules`).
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
from perlin_rl.noise.schedules import KSpeedSchedule, k_speed_for

__all__ = [
    "EXPLORATIONS",
    "GSDE",
    "NOISE_KINDS",
    "KSpeedSchedule",
    "NoiseProcess",
    "check_exploration",
    "exploration_params",
    "k_speed_for",
    "make_noise",
    "perlin",
]
