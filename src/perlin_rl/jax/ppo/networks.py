"""The actor and critic of SB3's MlpPolicy in flax: separate tanh MLPs, orthogonal init.

Gains as SB3's `ortho_init`: sqrt(2) for hidden layers, 0.01 for the action mean, 1 for the
value; the log std is a free parameter per action dimension, or with `std="softplus"` the
noisy SB3 policy's per-state std (`perlin_rl.sb3.distributions.SoftplusStd`).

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

from perlin_rl.policy_std import (
    SOFTPLUS_BETA,
    SOFTPLUS_EPSILON,
    SOFTPLUS_THRESHOLD,
    check_std,
)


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


def mlp(x: jax.Array, hidden: tuple[int, ...]) -> jax.Array:
    """Apply tanh Dense layers of widths `hidden` with orthogonal(sqrt 2) kernels (SB3's MLP).

    Called inside a flax module's compact method: the actor's and the critic's trunk.

    :param x: the input (..., features)
    :param hidden: the widths of the layers
    :return: the last layer's output
    """
    for width in hidden:
        dense = nn.Dense(width, kernel_init=orthogonal(math.sqrt(2)))
        x = jnp.tanh(dense(x))
    return x


def sharp_softplus(x: jax.Array) -> jax.Array:
    """Return torch's ``Softplus(beta=10, threshold=2)``: log(1 + e^(10 x)) / 10, x above 0.2.

    :param x: any array
    """
    z = SOFTPLUS_BETA * x
    # The clamp keeps exp finite in the branch `where` drops, and its gradient too.
    soft = jnp.log1p(jnp.exp(jnp.minimum(z, SOFTPLUS_THRESHOLD))) / SOFTPLUS_BETA
    return jnp.where(z > SOFTPLUS_THRESHOLD, x, soft)


class Actor(nn.Module):
    """The Gaussian policy's mean and log std.

    :ivar action_dim: the number of action dimensions
    :ivar hidden: the hidden layer widths (the paper's 64, 64)
    :ivar log_std_init: the initial log std (log of table 1's initial std 1.0)
    :ivar std: "sb3" (one learned log std per action dimension) or "softplus" (a std per
        state, ``softplus(Linear(latent) + exp(log_std_init)) + 1e-6`` with the sharp softplus
        and the linear layer of the SB3 option: orthogonal gain 0.01, zero bias, on the
        actor's last hidden layer)
    """

    action_dim: int
    hidden: tuple[int, ...] = (64, 64)
    log_std_init: float = 0.0
    std: str = "sb3"

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        """Return the action mean (..., action_dim) and the log std.

        :param obs: normalised observations (..., obs_dim)
        :return: the mean, and the log std of shape (action_dim,) for "sb3" or that of each
            observation, (..., action_dim), for "softplus"
        """
        std = check_std(self.std)
        # The head is made first, so its parameters keep their name (and init key) of before.
        head = nn.Dense(self.action_dim, kernel_init=orthogonal(0.01))
        latent = mlp(obs, self.hidden)
        mean = head(latent)
        if std == "softplus":
            linear = nn.Dense(self.action_dim, kernel_init=orthogonal(0.01), name="std_net")
            std = sharp_softplus(linear(latent) + math.exp(self.log_std_init))
            return mean, jnp.log(std + SOFTPLUS_EPSILON)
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
        return head(mlp(obs, self.hidden))[..., 0]


def gaussian_log_prob(mean: jax.Array, log_std: jax.Array, action: jax.Array) -> jax.Array:
    """Return the log density of a diagonal Gaussian, summed over action dimensions.

    :param mean: (..., d)
    :param log_std: (d,), or (..., d) for a std per state
    :param action: (..., d)
    """
    z = (action - mean) * jnp.exp(-log_std)
    return jnp.sum(-0.5 * z * z - log_std - 0.5 * math.log(2 * math.pi), axis=-1)


def gaussian_entropy(log_std: jax.Array) -> jax.Array:
    """Return the entropy of a diagonal Gaussian, summed over dimensions.

    :param log_std: (d,), or (..., d) for a std per state
    :return: the entropy, of shape (...)
    """
    return jnp.sum(log_std + 0.5 * (1.0 + math.log(2 * math.pi)), axis=-1)
