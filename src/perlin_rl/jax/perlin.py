"""Perlin noise on the sampling lines of the Perlin process in JAX, and its compositions.

Each value is a pure function of (episode seed, step), equal to `perlin_rl.noise.lines` and
`perlin_rl.noise.compositions` to float32 rounding; jit and vmap over envs, seeds and steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax.hashing import U64, chain, seed_key, standard_normal_pair, unit_angle
from perlin_rl.noise.lines import ROW_STRIDE
from perlin_rl.noise.normalize import PolyNormalizer, QuantileNormalizer, get_normalizer
from perlin_rl.noise.perlin import smoothstep

# k_speed is split into two 8-bit limbs and a rest, so that step * limb is exact in float32
# for steps below 2^16 and the lattice column and the position in it come out as in float64.
_LIMB_BITS = 8


def _limbs(k_speed: float) -> tuple[float, float, float]:
    parts = []
    rest = k_speed
    for _ in range(2):
        mantissa, exponent = math.frexp(rest)
        limb = math.floor(mantissa * 2**_LIMB_BITS) / 2**_LIMB_BITS * 2.0**exponent
        parts.append(limb)
        rest -= limb
    return parts[0], parts[1], rest


def line_position(step: jax.Array, k_speed: float) -> tuple[jax.Array, jax.Array]:
    """Return the lattice column floor(step * k_speed) and the position in it, in [0, 1).

    :param step: int32 steps, any shape
    :param k_speed: the step length along the line (a Python float)
    :return: int32 columns and float32 fractions of the shape of `step`
    """
    t = jnp.asarray(step).astype(jnp.float32)
    column = jnp.zeros(t.shape, jnp.float32)
    fraction = jnp.zeros(t.shape, jnp.float32)
    k1, k2, k3 = _limbs(float(k_speed))
    for limb in (k1, k2):
        exact = t * jnp.float32(limb)
        whole = jnp.floor(exact)
        column += whole
        fraction += exact - whole
    fraction += t * jnp.float32(k3)
    carry = jnp.floor(fraction)
    return (column + carry).astype(jnp.int32), fraction - carry


def line_values(
    seed: U64, step: jax.Array, k_speed: float, y_frac: float, n_dims: int
) -> jax.Array:
    """Evaluate raw 2-D Perlin noise at (step * k_speed, 2 i + y_frac), i < n_dims.

    :param seed: the Perlin seeds of the envs, shape (...)
    :param step: int32 steps of the same shape
    :param k_speed: the step length along the line
    :param y_frac: the fractional offset of the lines
    :param n_dims: the number of lines (action dimensions)
    :return: float32 array (..., n_dims)
    """
    column, fx = line_position(step, k_speed)
    fx = fx[..., None]
    rows = ROW_STRIDE * jnp.arange(n_dims, dtype=jnp.int32)
    key = seed_key(seed)
    sy = np.float32(smoothstep(y_frac))
    fy = np.float32(y_frac)

    def slope_intercept(col: jax.Array) -> tuple[jax.Array, jax.Array]:
        col_key = chain(key, col)
        col_key = U64(col_key.hi[..., None], col_key.lo[..., None])
        angle_lo = unit_angle(chain(col_key, rows))
        angle_hi = unit_angle(chain(col_key, rows + 1))
        slope = (1 - sy) * jnp.cos(angle_lo) + sy * jnp.cos(angle_hi)
        intercept = ((1 - sy) * fy) * jnp.sin(angle_lo) + (sy * (fy - 1)) * jnp.sin(angle_hi)
        return slope, intercept

    p0, q0 = slope_intercept(column)
    p1, q1 = slope_intercept(column + 1)
    w = smoothstep(fx)
    return (1 - w) * fx * p0 + (1 - w) * q0 + w * (fx - 1) * p1 + w * q1


def normalizer_fn(method: str, y_frac: float) -> Callable[[jax.Array], jax.Array]:
    """Return the numpy core's normaliser (`get_normalizer`) as a jittable function.

    :param method: "poly" or "quantile"
    :param y_frac: the fractional offset of the lines
    """
    normalizer = get_normalizer(method, y_frac)
    if isinstance(normalizer, PolyNormalizer):
        coefficients = tuple(np.float32(c) for c in normalizer.coefficients)

        def poly(x: jax.Array) -> jax.Array:
            total = jnp.full_like(x, coefficients[-1])
            for c in reversed(coefficients[:-1]):
                total = total * x * x + c
            return total * x

        return poly
    assert isinstance(normalizer, QuantileNormalizer)
    xp = jnp.asarray(normalizer.x, jnp.float32)
    fp = jnp.asarray(normalizer.z, jnp.float32)
    return lambda x: jnp.interp(x, xp, fp)


def hashed_normal(seed: U64, step: jax.Array, n_dims: int) -> jax.Array:
    """Return i.i.d. N(0, 1) values, a pure function of (seed, step, dimension).

    The same numbers as `perlin_rl.noise.compositions.hashed_normal`.

    :param seed: seeds of shape (...)
    :param step: int32 steps of the same shape
    :param n_dims: the number of dimensions
    :return: float32 array (..., n_dims)
    """
    key = chain(seed_key(seed), step)
    key = U64(key.hi[..., None], key.lo[..., None])
    first, second = standard_normal_pair(chain(key, jnp.arange((n_dims + 1) // 2)))
    return jnp.concatenate([first, second], axis=-1)[..., :n_dims]
