"""The Perlin fields a sampling line can read: the paper's (section 2.2) and the package's.

A field is a fade (the blending weight of the upper corner) and a law of lattice gradients.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.hashing import chain, seed_key, unit_angle
from perlin_rl.noise.perlin import smoothstep

PAPER_FIELD = "paper"
PACKAGE_FIELD = "perlin-noise"
# "paper": smoothstep fade and unit gradients, as section 2.2 and appendix G write it.
# "perlin-noise": the field of the `perlin-noise` package (1.14) that the published code
# samples: the quintic fade 6t^5 - 15t^4 + 10t^3, gradients whose components are each
# uniform in [-1, 1] (not unit vectors), and one gradient per lattice index x + 10 y + 1.
FIELDS = (PAPER_FIELD, PACKAGE_FIELD)
PACKAGE_GRADIENT_SCALE = 2.0**-23
"""The package field's gradient component is a 24-bit field of the key times this, minus 1."""


def check_field(field: object) -> str:
    """Return `field` if it names a Perlin field, else raise ValueError.

    :param field: the candidate field name
    :return: the field name
    """
    return check_choice("field", field, FIELDS)


def quintic_fade(t: np.ndarray) -> np.ndarray:
    """Return Perlin's improved fade 6t^5 - 15t^4 + 10t^3 (C2: zero first and second slope).

    :param t: positions in the cell, in [0, 1]
    :return: weights of the same shape and dtype
    """
    return t * t * t * (t * (t * 6 - 15) + 10)


def fade_of(field: str) -> Callable[[np.ndarray], np.ndarray]:
    """Return the fade of `field`: smoothstep for the paper, the quintic for the package.

    :param field: one of FIELDS
    :return: the fade function
    """
    return quintic_fade if check_field(field) == PACKAGE_FIELD else smoothstep


def lattice_keys_2d(
    seeds: np.ndarray, columns: np.ndarray, rows: np.ndarray, field: str
) -> np.ndarray:
    """Hash the 2-D lattice points (column, row) of each env's seed into gradient keys.

    The paper's field hashes the seed, then the column, then the row: every lattice point has
    its own gradient. The package hashes a point by the single index max(1, |x + 10 y + 1|)
    (`perlin_noise.tools.hasher`), so points with equal x + 10 y share a gradient: on a line
    the upper row at column x repeats the lower row at x + 10, and dimension i + 1 (rows 2 i + 2,
    2 i + 3) repeats dimension i 20 columns later. That index is kept, with our hash of it.

    :param seeds: uint64 array (m,), one seed per env
    :param columns: int64 array (m, n_cols) of lattice columns
    :param rows: int64 array (n_dims,) of lattice rows
    :param field: one of FIELDS
    :return: uint64 keys (m, n_cols, n_dims)
    """
    key = seed_key(seeds)[:, None, None]
    if check_field(field) == PAPER_FIELD:
        return chain(chain(key, columns[:, :, None]), rows)
    index = np.maximum(1, np.abs(columns[:, :, None] + 10 * rows + 1))
    return chain(key, index)


def gradients_2d(key: np.ndarray, field: str, dtype: type = np.float32) -> np.ndarray:
    """Return the 2-D gradient of each lattice key of `field`, components on the last axis.

    The paper's gradient is (cos a, sin a) with a uniform angle from the key's top 24 bits.
    The package's has x and y uniform in [-1, 1), from the key's bits 40-63 and 16-39.

    :param key: uint64 lattice keys (seed and lattice point hashed)
    :param field: one of FIELDS
    :param dtype: float type of the result
    :return: array (*key.shape, 2) of `dtype`
    """
    if check_field(field) == PAPER_FIELD:
        angle = unit_angle(key, dtype)
        return np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    gx = (key >> 40).astype(dtype) * dtype(PACKAGE_GRADIENT_SCALE) - dtype(1)
    gy = ((key >> 16) & 0xFFFFFF).astype(dtype) * dtype(PACKAGE_GRADIENT_SCALE) - dtype(1)
    return np.stack([gx, gy], axis=-1)
