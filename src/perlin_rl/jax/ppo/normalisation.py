"""Observation and reward normalisation as SB3's VecNormalize does it, as pure functions.

Running mean and variance of observations (clipped to +-10 after scaling), and rewards scaled
by the std of the discounted return, whose accumulator restarts at episode ends.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from rejax.algos.mixins import RMSState, update_rms

# VecNormalize's defaults.
CLIP = 10.0
EPSILON = 1e-8


class NormState(NamedTuple):
    """The statistics of VecNormalize.

    :ivar obs: running mean/var of observations
    :ivar ret: running mean/var of the discounted returns
    :ivar returns: (n_envs,), each env's discounted return so far
    """

    obs: RMSState
    ret: RMSState
    returns: jax.Array


def init_norm(obs_shape: tuple[int, ...], n_envs: int) -> NormState:
    """Return fresh statistics (mean 0, var 1, count 1e-4, as SB3's RunningMeanStd).

    :param obs_shape: the shape of one observation
    :param n_envs: the number of envs
    """
    return NormState(RMSState.create(obs_shape), RMSState.create(()), jnp.zeros(n_envs))


def normalize_obs(state: NormState, obs: jax.Array, enabled: bool) -> jax.Array:
    """Scale observations with the current statistics, clipped to +-10.

    :param state: the statistics
    :param obs: observations (..., obs_dim)
    :param enabled: False returns `obs` unchanged
    """
    if not enabled:
        return obs
    scaled = (obs - state.obs.mean) / jnp.sqrt(state.obs.var + EPSILON)
    return jnp.clip(scaled, -CLIP, CLIP)


def update_obs(state: NormState, obs: jax.Array, enabled: bool) -> NormState:
    """Add a batch of observations (n_envs, obs_dim) to the statistics.

    :param state: the statistics
    :param obs: the batch
    :param enabled: False leaves the statistics as they are
    """
    return state._replace(obs=update_rms(state.obs, obs)) if enabled else state


def normalize_reward(
    state: NormState, reward: jax.Array, done: jax.Array, gamma: float, enabled: bool
) -> tuple[NormState, jax.Array]:
    """Update the return statistics with this step and scale its rewards, clipped to +-10.

    :param state: the statistics
    :param reward: (n_envs,) raw rewards
    :param done: (n_envs,) episode ends at this step
    :param gamma: the discount of the return accumulator
    :param enabled: False returns the rewards unchanged
    """
    if not enabled:
        return state, reward
    returns = state.returns * gamma + reward
    ret = update_rms(state.ret, returns)
    scaled = jnp.clip(reward / jnp.sqrt(ret.var + EPSILON), -CLIP, CLIP)
    return state._replace(ret=ret, returns=jnp.where(done, 0.0, returns)), scaled
