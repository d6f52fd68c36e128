"""Perlin noise on the sampling lines of the Perlin process in JAX, and its compositions.

Each value is a pure function of (episode seed, step), equal to `perlin_rl.noise.lines` and
`perlin_rl.noise.compositions` to float32 rounding on either field of `perlin_rl.noise.fields`;
jit and vmap over envs, seeds and steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax.hashing import U64, chain, seed_key, standard_normal_pair, unit_angle
from perlin_rl.noise.fields import PACKAGE_GRADIENT_SCALE, PAPER_FIELD, check_field, fade_of
from perlin_rl.noise.lines import ROW_STRIDE
from perlin_rl.noise.normalize import PolyNormalizer, QuantileNormalizer, get_normalizer

# k_speed is split into 4-bit limbs and a rest, so that step * limb is exact in float32 for
# steps below 2^20 and the lattice column and the position in it come out as in float64 (a
# step counter that never restarts reaches 125,000 in 500k steps of 4 envs).
_LIMB_BITS = 4
MAX_EXACT_STEP = 2 ** (24 - _LIMB_BITS)
# Limbs are split off until step * rest stays below 1 for every exact step.
_MAX_REST = 1.0 / MAX_EXACT_STEP


def _limbs(k_speed: float) -> tuple[tuple[float, ...], float]:
    parts = []
    rest = k_speed
    while rest > _MAX_REST:
        mantissa, exponent = math.frexp(rest)
        limb = math.floor(mantissa * 2**_LIMB_BITS) / 2**_LIMB_BITS * 2.0**exponent
        parts.append(limb)
        rest -= limb
    return tuple(parts), rest


def line_position(step: jax.Array, k_speed: float) -> tuple[jax.Array, jax.Array]:
    """Return the lattice column floor(step * k_speed) and the position in it, in [0, 1).

    :param step: int32 steps, any shape (exact below `MAX_EXACT_STEP`, 2^20)
    :param k_speed: the step length along the line (a Python float)
    :return: int32 columns and float32 fractions of the shape of `step`
    """
    t = jnp.asarray(step).astype(jnp.float32)
    column = jnp.zeros(t.shape, jnp.float32)
    fraction = jnp.zeros(t.shape, jnp.float32)
    limbs, rest = _limbs(float(k_speed))
    for limb in limbs:
        exact = t * jnp.float32(limb)
        whole = jnp.floor(exact)
        fraction += exact - whole
        # Carry at once, so the fraction stays below 2 and keeps its last bits.
        carry = jnp.floor(fraction)
        column += whole + carry
        fraction -= carry
    fraction += t * jnp.float32(rest)
    carry = jnp.floor(fraction)
    return (column + carry).astype(jnp.int32), fraction - carry


def _traced_limbs(speed: jax.Array) -> tuple[jax.Array, ...]:
    # The float32 speed cut into 4-bit limbs by masking its mantissa: the limbs sum to it
    # exactly and each has at most 4 significant bits, as `_limbs` does for a Python float.
    bits = jax.lax.bitcast_convert_type(jnp.asarray(speed, jnp.float32), jnp.uint32)
    kept = []
    for significant in range(_LIMB_BITS, 25, _LIMB_BITS):
        mask = jnp.uint32((0xFFFFFFFF << (24 - significant)) & 0xFFFFFFFF)
        kept.append(jax.lax.bitcast_convert_type(bits & mask, jnp.float32))
    return tuple(b - a for a, b in zip([jnp.float32(0), *kept[:-1]], kept, strict=True))


def line_offset(step: jax.Array, speed: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Return floor(step * speed) and the rest in [0, 1) for a traced float32 speed.

    As `line_position`, exact below `MAX_EXACT_STEP` steps for the float32 value of the speed:
    a k_speed schedule's speed is computed inside jit, so it cannot be split in Python.

    :param step: int32 steps, any shape
    :param speed: a float32 scalar (or an array broadcastable to `step`), > 0
    :return: int32 columns and float32 fractions of the broadcast shape
    """
    t = jnp.asarray(step).astype(jnp.float32)
    column = jnp.zeros(t.shape, jnp.float32)
    fraction = jnp.zeros(t.shape, jnp.float32)
    for limb in _traced_limbs(speed):
        exact = t * limb
        whole = jnp.floor(exact)
        fraction += exact - whole
        carry = jnp.floor(fraction)
        column += whole + carry
        fraction -= carry
    return column.astype(jnp.int32), fraction


def _gradients(key: U64, field: str) -> tuple[jax.Array, jax.Array]:
    # The gradient (x, y) of each lattice key, as `perlin_rl.noise.fields.gradients_2d`.
    if field == PAPER_FIELD:
        angle = unit_angle(key)
        return jnp.cos(angle), jnp.sin(angle)
    scale = jnp.float32(PACKAGE_GRADIENT_SCALE)
    # The package's components: the key's bits 40-63 and bits 16-39, each uniform in [-1, 1).
    gx = (key.hi >> 8).astype(jnp.float32) * scale - 1
    middle = (key.lo >> 16) | ((key.hi & 0xFF) << 16)
    return gx, middle.astype(jnp.float32) * scale - 1


def line_values(
    seed: U64,
    step: jax.Array,
    k_speed: float,
    y_frac: float,
    n_dims: int,
    field: str = PAPER_FIELD,
    first_line: jax.Array | int = 0,
) -> jax.Array:
    """Evaluate raw 2-D Perlin noise at (step * k_speed, 2 (first_line + i) + y_frac), i < n_dims.

    :param seed: the Perlin seeds of the envs, shape (...)
    :param step: int32 steps of the same shape
    :param k_speed: the step length along the line
    :param y_frac: the fractional offset of the lines
    :param n_dims: the number of lines (action dimensions)
    :param field: the Perlin field, one of `perlin_rl.noise.fields.FIELDS`
    :param first_line: int32 index of each env's first line, broadcastable to (...): 0 for an
        env's own field, e * n_dims for env e on lines shared with others
    :return: float32 array (..., n_dims)
    """
    column, fx = line_position(step, k_speed)
    return line_values_at(seed, column, fx, y_frac, n_dims, field, first_line)


def line_values_at(
    seed: U64,
    column: jax.Array,
    fraction: jax.Array,
    y_frac: float,
    n_dims: int,
    field: str = PAPER_FIELD,
    first_line: jax.Array | int = 0,
) -> jax.Array:
    """Evaluate raw 2-D Perlin noise at (column + fraction, 2 (first_line + i) + y_frac).

    :param seed: the Perlin seeds of the envs, shape (...)
    :param column: int32 lattice columns of the same shape
    :param fraction: float32 positions in the columns' cells, in [0, 1)
    :param y_frac: the fractional offset of the lines
    :param n_dims: the number of lines (action dimensions)
    :param field: the Perlin field, one of `perlin_rl.noise.fields.FIELDS`
    :param first_line: int32 index of each env's first line, as `line_values`
    :return: float32 array (..., n_dims)
    """
    fade = fade_of(check_field(field))
    fx = fraction[..., None]
    line = jnp.asarray(first_line, jnp.int32)[..., None] + jnp.arange(n_dims, dtype=jnp.int32)
    rows = ROW_STRIDE * line
    key = seed_key(seed)
    sy = np.float32(fade(y_frac))
    fy = np.float32(y_frac)

    def corner_keys(col: jax.Array) -> tuple[U64, U64]:
        # The keys of the lower and upper lattice rows of each line at column `col`.
        if field == PAPER_FIELD:
            col_key = chain(key, col)
            col_key = U64(col_key.hi[..., None], col_key.lo[..., None])
            return chain(col_key, rows), chain(col_key, rows + 1)
        # The package's one lattice index per point (`perlin_rl.noise.fields.lattice_keys_2d`).
        seed_keys = U64(key.hi[..., None], key.lo[..., None])
        index = col[..., None] + 10 * rows + 1
        lower = chain(seed_keys, jnp.maximum(1, jnp.abs(index)))
        return lower, chain(seed_keys, jnp.maximum(1, jnp.abs(index + 10)))

    def slope_intercept(col: jax.Array) -> tuple[jax.Array, jax.Array]:
        lower, upper = corner_keys(col)
        gx_lo, gy_lo = _gradients(lower, field)
        gx_hi, gy_hi = _gradients(upper, field)
        slope = (1 - sy) * gx_lo + sy * gx_hi
        intercept = ((1 - sy) * fy) * gy_lo + (sy * (fy - 1)) * gy_hi
        return slope, intercept

    p0, q0 = slope_intercept(column)
    p1, q1 = slope_intercept(column + 1)
    w = fade(fx)
    return (1 - w) * fx * p0 + (1 - w) * q0 + w * (fx - 1) * p1 + w * q1


def normalizer_fn(
    method: str, y_frac: float, field: str = PAPER_FIELD
) -> Callable[[jax.Array], jax.Array]:
    """Return the numpy core's normaliser (`get_normalizer`) as a jittable function.

    :param method: "poly", "quantile" or "constant"
    :param y_frac: the fractional offset of the lines
    :param field: the Perlin field the normaliser is for
    """
    normalizer = get_normalizer(method, y_frac, field)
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
