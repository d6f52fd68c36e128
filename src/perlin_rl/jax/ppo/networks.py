"""The actor and critic of SB3's MlpPolicy in flax: separate tanh MLPs, orthogonal init.

Gains as SB3's `ortho_init`: sqrt(2) for hidden layers, 0.01 for the action mean, 1 for the
value; the log std is a free parameter per action dimension.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
from flax import linen as nn


def _mlp(x: jax.Array, hidden: tuple[int, ...]) -> jax.Array:
    for width in hidden:
        dense = nn.Dense(width, kernel_init=nn.initializers.orthogonal(math.sqrt(2)))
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
        head = nn.Dense(self.action_dim, kernel_init=nn.initializers.orthogonal(0.01))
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
        head = nn.Dense(1, kernel_init=nn.initializers.orthogonal(1.0))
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
