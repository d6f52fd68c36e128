"""Counter-based randomness: a well-mixed 64-bit hash turned into uniform angles and Gaussians.

Perlin gradients and the white part of dirty Perlin are pure functions of (seed, coordinates).
"""

from __future__ import annotations

import numpy as np

GOLDEN = 0x9E3779B97F4A7C15
SPLITMIX_MUL1 = 0xBF58476D1CE4E5B9
"""The first multiplier of splitmix64's finaliser (the JAX twin uses the same)."""
SPLITMIX_MUL2 = 0x94D049BB133111EB
"""The second multiplier of splitmix64's finaliser."""
TWO_PI = 2.0 * np.pi
"""The span of the uniform angles the hash gives."""


def mix64(z: np.ndarray) -> np.ndarray:
    """Apply the splitmix64 finaliser, a bijection of uint64 with full avalanche.

    :param z: uint64 array (not modified)
    :return: the mixed uint64 array (multiplication wraps modulo 2^64)
    """
    z = z ^ (z >> 30)
    z *= SPLITMIX_MUL1
    z ^= z >> 27
    z *= SPLITMIX_MUL2
    z ^= z >> 31
    return z


def seed_key(seed: int | np.ndarray) -> np.ndarray:
    """Hash a seed (or an array of seeds) into the key that starts a coordinate chain.

    :param seed: integer seed(s); Python ints are taken modulo 2^64
    :return: uint64 array of at least one dimension
    """
    if isinstance(seed, np.ndarray):
        seeds = seed.astype(np.uint64)
    else:
        seeds = np.array([int(seed) % 2**64], dtype=np.uint64)
    return mix64(np.atleast_1d(seeds) + GOLDEN)


def chain(key: np.ndarray, coordinate: np.ndarray) -> np.ndarray:
    """Fold one integer coordinate into a hash key: mix64(key + coordinate * GOLDEN).

    Chaining one coordinate at a time lets callers hash a shared prefix (seed, x column) once
    and reuse it for every row, which is what makes the sampling lines cheap.

    :param key: uint64 keys, broadcastable against `coordinate`
    :param coordinate: int64 lattice coordinates
    :return: uint64 keys of the broadcast shape
    """
    return mix64(key + coordinate.astype(np.uint64) * np.uint64(GOLDEN))


def unit_angle(key: np.ndarray, dtype: type = np.float64) -> np.ndarray:
    """Turn hash keys into angles uniform on [0, 2*pi) from their top 24 bits.

    :param key: uint64 keys
    :param dtype: float type of the result
    :return: angles of `dtype`
    """
    return (key >> 40).astype(dtype) * dtype(TWO_PI / 2**24)


def standard_normal_pair(
    key: np.ndarray, dtype: type = np.float64
) -> tuple[np.ndarray, np.ndarray]:
    """Turn hash keys into two independent N(0, 1) values each (Box-Muller).

    float64 uses the two 32-bit halves of the key, float32 two 24-bit fields (|z| <= 5.8).

    :param key: uint64 keys
    :param dtype: float type of the result
    :return: two arrays of the shape of `key`
    """
    if dtype == np.float32:
        u1 = ((key >> 40) + 1).astype(np.float32) * np.float32(2.0**-24)
        u2 = ((key >> 8) & 0xFFFFFF).astype(np.float32) * np.float32(TWO_PI * 2.0**-24)
    else:
        u1 = ((key >> 32) + 1).astype(np.float64) * 2.0**-32
        u2 = (key & 0xFFFFFFFF).astype(np.float64) * (TWO_PI * 2.0**-32)
    radius = np.sqrt(dtype(-2.0) * np.log(u1))
    return radius * np.cos(u2), radius * np.sin(u2)
