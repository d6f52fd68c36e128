"""Perlin gradient noise of any dimension, vectorised over points (paper section 2.2, appendix G).

Gradients are unit vectors uniform on the sphere, a pure function of (lattice point, seed).
"""

from __future__ import annotations

import itertools
from numbers import Integral

import numpy as np

from perlin_rl.noise.hashing import GOLDEN, chain, mix64, seed_key, standard_normal_pair, unit_angle

# From 2^52 on a float64 has no fractional part: every point would be a lattice point (noise 0).
MAX_COORDINATE = 2.0**52


def smoothstep(t: np.ndarray) -> np.ndarray:
    """Return the smoothstep 3t^2 - 2t^3, the blending weight of the upper corner.

    :param t: positions in the cell, in [0, 1]
    :return: weights of the same shape and dtype
    """
    return t * t * (3 - 2 * t)


def lattice_key(lattice: np.ndarray, seed: int | np.ndarray) -> np.ndarray:
    """Hash integer lattice points with a seed, one coordinate at a time.

    :param lattice: int64 array (..., n) of lattice points
    :param seed: integer seed, or uint64 seeds broadcastable to `lattice.shape[:-1]`
    :return: uint64 keys of shape `lattice.shape[:-1]`
    """
    key = seed_key(seed)
    for axis in range(lattice.shape[-1]):
        key = chain(key, lattice[..., axis])
    return key


def lattice_gradients(lattice: np.ndarray, seed: int | np.ndarray) -> np.ndarray:
    """Return the unit gradient of every lattice point, uniform on the sphere S^(n-1).

    The gradient is a normalised Gaussian vector. In one and two dimensions the same law is
    drawn more cheaply: a random sign, and (cos a, sin a) with a uniform angle a.

    :param lattice: int64 array (..., n) of lattice points
    :param seed: integer seed, or uint64 seeds broadcastable to `lattice.shape[:-1]`
    :return: float64 array (..., n) of unit vectors
    """
    n = lattice.shape[-1]
    key = lattice_key(lattice, seed)
    if n == 1:
        return np.where(key >> 63, 1.0, -1.0)[..., None]
    if n == 2:
        angle = unit_angle(key)
        return np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    components = []
    for pair in range((n + 1) // 2):
        components.extend(standard_normal_pair(mix64(key + np.uint64((pair + 1) * GOLDEN % 2**64))))
    gaussian = np.stack(components[:n], axis=-1)
    norm = np.linalg.norm(gaussian, axis=-1, keepdims=True)
    return gaussian / np.maximum(norm, np.finfo(np.float64).tiny)


def check_seed(seed: object, name: str = "seed") -> int:
    """Return `seed` as an int, or raise ValueError if it is not an integer.

    :param seed: the candidate seed
    :param name: the parameter name used in the error message
    :return: the seed as a Python int
    """
    if isinstance(seed, bool) or not isinstance(seed, Integral):
        raise ValueError(f"{name} must be an integer, got {seed!r}")
    return int(seed)


def perlin(points: np.ndarray, seed: int = 0) -> np.ndarray:
    """Evaluate n-dimensional Perlin noise at every point.

    Zero at every lattice point, bounded by sqrt(n)/2, C1-continuous; fields of different seeds
    are independent. The corner i of a cell gets weight prod_k s(t_k) if i_k is the upper
    corner, else 1 - s(t_k), with s the smoothstep (the blending of appendix G).

    :param points: float array (..., n), n >= 1, of finite coordinates of magnitude below
        `MAX_COORDINATE` (2^52)
    :param seed: integer seed of the gradient field (taken modulo 2^64)
    :return: float64 array of shape `points.shape[:-1]`
    """
    seed = check_seed(seed)
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim == 0 or pts.shape[-1] < 1:
        raise ValueError(f"points must have shape (..., n) with n >= 1, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError("points must be finite; got NaN or infinite coordinates")
    largest = float(np.max(np.abs(pts), initial=0.0))
    if largest >= MAX_COORDINATE:
        raise ValueError(
            f"points must have coordinates of magnitude below 2^52 (there a float64 has no "
            f"fractional part left), got one of {largest:.3g}"
        )
    n = pts.shape[-1]
    flat = pts.reshape(-1, n)
    cell = np.floor(flat)
    frac = flat - cell
    cell = cell.astype(np.int64)
    upper = smoothstep(frac)
    lower = 1.0 - upper
    total = np.zeros(flat.shape[0])
    # The loop runs over the 2^n corners of the cell, never over points.
    for corner in itertools.product((0, 1), repeat=n):
        offset = np.array(corner, dtype=np.int64)
        gradient = lattice_gradients(cell + offset, seed)
        dot = np.einsum("pk,pk->p", gradient, frac - offset)
        weight = np.prod(np.where(offset.astype(bool), upper, lower), axis=-1)
        total += weight * dot
    return total.reshape(pts.shape[:-1])
