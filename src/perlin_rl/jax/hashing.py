"""The counter-based hash of `perlin_rl.noise.hashing` in JAX, on uint64 held as two uint32.

JAX runs in 32 bits unless x64 is switched on globally, so a 64-bit key is a (hi, lo) pair and
the splitmix64 arithmetic is spelled out on halves; the bits are those of the numpy core.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.noise.hashing import GOLDEN, SPLITMIX_MUL1, SPLITMIX_MUL2, TWO_PI

_MASK32 = 0xFFFFFFFF
_MASK16 = 0xFFFF


class U64(NamedTuple):
    """Unsigned 64-bit integers as two uint32 arrays of one shape (a pytree: vmap splits both).

    :ivar hi: the upper 32 bits
    :ivar lo: the lower 32 bits
    """

    hi: jax.Array
    lo: jax.Array

    @classmethod
    def from_numpy(cls, values: np.ndarray | int) -> U64:
        """Split numpy uint64 values (or one Python int, modulo 2^64) into halves.

        :param values: uint64 array or int
        :return: the same numbers as a U64 of jnp arrays
        """
        array = np.asarray(values % 2**64 if isinstance(values, int) else values, np.uint64)
        hi = (array >> np.uint64(32)).astype(np.uint32)
        lo = (array & np.uint64(_MASK32)).astype(np.uint32)
        return cls(jnp.asarray(hi), jnp.asarray(lo))

    @classmethod
    def constant(cls, value: int) -> U64:
        """Return a Python int (modulo 2^64) as a scalar U64.

        :param value: the integer
        """
        value %= 2**64
        return cls(jnp.uint32(value >> 32), jnp.uint32(value & _MASK32))

    def to_numpy(self) -> np.ndarray:
        """Join the halves into a numpy uint64 array."""
        hi = np.asarray(self.hi).astype(np.uint64)
        return (hi << np.uint64(32)) | np.asarray(self.lo).astype(np.uint64)


def random_u64(key: jax.Array, shape: tuple[int, ...]) -> U64:
    """Draw uniform 64-bit integers, e.g. fresh episode seeds.

    :param key: a PRNG key
    :param shape: the shape of the result
    """
    bits = jax.random.bits(key, (*shape, 2), dtype=jnp.uint32)
    return U64(bits[..., 0], bits[..., 1])


def _mul32_wide(a: jax.Array, b: int) -> tuple[jax.Array, jax.Array]:
    # The full 64-bit product of uint32 a and a 32-bit constant, from 16-bit limbs.
    a0, a1 = a & _MASK16, a >> 16
    b0, b1 = jnp.uint32(b & _MASK16), jnp.uint32(b >> 16)
    p00, p01, p10, p11 = a0 * b0, a0 * b1, a1 * b0, a1 * b1
    mid = (p00 >> 16) + (p01 & _MASK16) + (p10 & _MASK16)
    lo = (p00 & _MASK16) | (mid << 16)
    hi = p11 + (p01 >> 16) + (p10 >> 16) + (mid >> 16)
    return hi, lo


def mul(x: U64, constant: int) -> U64:
    """Multiply by a 64-bit constant modulo 2^64.

    :param x: the factor
    :param constant: a Python int in [0, 2^64)
    """
    c_hi, c_lo = constant >> 32, constant & _MASK32
    hi, lo = _mul32_wide(x.lo, c_lo)
    hi = hi + x.lo * jnp.uint32(c_hi) + x.hi * jnp.uint32(c_lo)
    return U64(hi, lo)


def add(x: U64, y: U64) -> U64:
    """Add modulo 2^64 (with the carry of the lower halves).

    :param x: a summand
    :param y: a summand, broadcastable against `x`
    """
    lo = x.lo + y.lo
    carry = (lo < x.lo).astype(jnp.uint32)
    return U64(x.hi + y.hi + carry, lo)


def _xor_shift_right(x: U64, shift: int) -> U64:
    # x ^ (x >> shift) for 0 < shift < 32.
    lo = x.lo ^ ((x.lo >> shift) | (x.hi << (32 - shift)))
    return U64(x.hi ^ (x.hi >> shift), lo)


def mix64(z: U64) -> U64:
    """Apply the splitmix64 finaliser, bit for bit as `perlin_rl.noise.hashing.mix64`.

    :param z: the keys
    """
    z = mul(_xor_shift_right(z, 30), SPLITMIX_MUL1)
    z = mul(_xor_shift_right(z, 27), SPLITMIX_MUL2)
    return _xor_shift_right(z, 31)


def from_int(coordinate: jax.Array) -> U64:
    """Return int32 coordinates as uint64, negative ones sign-extended as numpy's cast does.

    :param coordinate: int32 array
    """
    lo = coordinate.astype(jnp.uint32)
    hi = jnp.where(coordinate < 0, jnp.uint32(_MASK32), jnp.uint32(0))
    return U64(hi, lo)


def seed_key(seeds: U64) -> U64:
    """Hash episode seeds into the keys that start a coordinate chain: mix64(seed + GOLDEN).

    :param seeds: the seeds
    """
    return mix64(add(seeds, U64.constant(GOLDEN)))


def chain(key: U64, coordinate: jax.Array) -> U64:
    """Fold one integer coordinate into a key: mix64(key + coordinate * GOLDEN).

    :param key: the keys, broadcastable against `coordinate`
    :param coordinate: int32 lattice coordinates
    """
    return mix64(add(key, mul(from_int(jnp.asarray(coordinate, jnp.int32)), GOLDEN)))


def unit_angle(key: U64) -> jax.Array:
    """Return angles uniform on [0, 2 pi) from the top 24 bits of the keys (float32).

    :param key: the keys
    """
    return (key.hi >> 8).astype(jnp.float32) * jnp.float32(TWO_PI / 2**24)


def standard_normal_pair(key: U64) -> tuple[jax.Array, jax.Array]:
    """Return two N(0, 1) values per key by Box-Muller on two 24-bit fields (float32).

    :param key: the keys
    """
    u1 = ((key.hi >> 8) + 1).astype(jnp.float32) * jnp.float32(2.0**-24)
    u2 = (key.lo >> 8).astype(jnp.float32) * jnp.float32(TWO_PI * 2.0**-24)
    radius = jnp.sqrt(jnp.float32(-2.0) * jnp.log(u1))
    return radius * jnp.cos(u2), radius * jnp.sin(u2)
