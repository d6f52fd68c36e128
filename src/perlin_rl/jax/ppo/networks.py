"""The actor and critic of SB3's MlpPolicy in flax: separate tanh MLPs, orthogonal init.

Gains as SB3's `ortho_init`: sqrt(2) for hidden layers, 0.01 for the action mean, 1 for the
value; the log std is a free parameter per action dimension.

The orthogonal matrices are jax's (`jax.random.orthogonal`: the Q of a Gaussian matrix, signs
fixed by R's diagonal) computed by Householder reflections in plain jax operations instead of
LAPACK. On XLA's CPU runtime (jaxlib 0.10.2) LAPACK's batched QR, as a vmapped init calls it,
runs on a worker of the intra-op thread pool and waits there for its batch's slices to run in
the same pool: two such QRs at once (actor's and critic's) on a 2-thread pool wait for each
other for ever. Reflections have no such call.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
from flax import linen as nn
from jax.typing import DTypeLike


def householder_q(z: jax.Array) -> jax.Array:
    """Return the Q factor of `z`'s QR decomposition, with R's diagonal made positive.

    :param z: a (p, q) matrix, p >= q, of full column rank
    :return: the (p, q) matrix of orthonormal columns with ``z = Q R``, ``diag(R) > 0``
    """
    p, q = z.shape
    rows = jnp.arange(p)

    def reflect(k: jax.Array, carry: tuple[jax.Array, jax.Array]) -> tuple[jax.Array, jax.Array]:
        r, reflectors = carry
        x = jnp.where(rows >= k, r[:, k], 0.0)
        alpha = -jnp.where(r[k, k] >= 0, 1.0, -1.0) * jnp.sqrt(jnp.sum(x * x))
        v = x.at[k].add(-alpha)
        v = v / jnp.sqrt(jnp.sum(v * v))
        return r - 2.0 * jnp.outer(v, v @ r), reflectors.at[k].set(v)

    r, reflectors = jax.lax.fori_loop(0, q, reflect, (z, jnp.zeros((q, p), z.dtype)))

    def apply(i: jax.Array, m: jax.Array) -> jax.Array:
        v = reflectors[q - 1 - i]
        return m - 2.0 * jnp.outer(v, v @ m)

    m = jax.lax.fori_loop(0, q, apply, jnp.eye(p, q, dtype=z.dtype))
    return m * jnp.sign(jnp.diagonal(r))[None, :]


def orthogonal(scale: float = 1.0) -> nn.initializers.Initializer:
    """Return an init of a (fan_in, fan_out) kernel as `flax.linen.initializers.orthogonal`.

    The same matrix as flax's for the same key (to float32 rounding), without LAPACK.

    :param scale: the gain the orthogonal matrix is multiplied by
    """

    def init(key: jax.Array, shape: tuple[int, ...], dtype: DTypeLike = jnp.float32) -> jax.Array:
        n_rows, n_cols = shape
        z = jax.random.normal(key, (max(n_rows, n_cols), min(n_rows, n_cols)), dtype)
        q = householder_q(z)
        return jnp.asarray(scale, dtype) * (q.T if n_rows < n_cols else q)

    return init


def _mlp(x: jax.Array, hidden: tuple[int, ...]) -> jax.Array:
    for width in hidden:
        dense = nn.Dense(width, kernel_init=orthogonal(math.sqrt(2)))
        x = jnp.tanh(dense(x))
    return x


class Actor(nn.Module):
    """The Gaussian policy's mean and log std.

    :ivar action_dim: the number of action dimensions
    :ivar hidden: the hidden layer widths (the paper's 64, 64)
    :ivar log_std_init: the initial log std (log of table 1's initial std 1.0)
    """

    action_dim: int
    hidden: tuple[int, ...] = (64, 64)
    log_std_init: float = 0.0

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        """Return the action mean (..., action_dim) and the log std (action_dim,).

        :param obs: normalised observations (..., obs_dim)
        """
        head = nn.Dense(self.action_dim, kernel_init=orthogonal(0.01))
        mean = head(_mlp(obs, self.hidden))
        init = nn.initializers.constant(self.log_std_init)
        return mean, self.param("log_std", init, (self.action_dim,))


class Critic(nn.Module):
    """The state value.

    :ivar hidden: the hidden layer widths
    """

    hidden: tuple[int, ...] = (64, 64)

    @nn.compact
    def __call__(self, obs: jax.Array) -> jax.Array:
        """Return the value of each observation, shape (...).

        :param obs: normalised observations (..., obs_dim)
        """
        head = nn.Dense(1, kernel_init=orthogonal(1.0))
        return head(_mlp(obs, self.hidden))[..., 0]


def gaussian_log_prob(mean: jax.Array, log_std: jax.Array, action: jax.Array) -> jax.Array:
    """Return the log density of a diagonal Gaussian, summed over action dimensions.

    :param mean: (..., d)
    :param log_std: (d,)
    :param action: (..., d)
    """
    z = (action - mean) * jnp.exp(-log_std)
    return jnp.sum(-0.5 * z * z - log_std - 0.5 * math.log(2 * math.pi), axis=-1)


def gaussian_entropy(log_std: jax.Array) -> jax.Array:
    """Return the entropy of a diagonal Gaussian, summed over dimensions.

    :param log_std: (d,)
    """
    return jnp.sum(log_std + 0.5 * (1.0 + math.log(2 * math.pi)))
