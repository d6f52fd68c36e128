"""gSDE for the many-seed PPO: SB3 2.9's `use_sde=True` policy, its matrices and its PPO.

As SB3's `StateDependentNoiseDistribution` with PPO's defaults (full_std, exp, no squash,
learn_features False): the noise is the actor's last hidden layer times an exploration matrix
per env drawn from N(0, exp(log_std)), at the rollout's start and every `sde_sample_freq` steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
from flax import linen as nn
from flax import struct

from perlin_rl.jax.ppo.algorithm import NoisyPPO
from perlin_rl.jax.ppo.networks import Critic, mlp, orthogonal

# SB3's `epsilon` of the distribution, added to the variance before its square root.
GSDE_EPSILON = 1e-6


def gsde_log_std(latent_sde: jax.Array, log_std: jax.Array) -> jax.Array:
    """Return the log of gSDE's std per state: sqrt(latent^2 @ exp(log_std)^2 + 1e-6).

    :param latent_sde: (..., latent_dim), the features the noise is a linear map of
    :param log_std: (latent_dim, action_dim), the log std of the matrices' entries
    :return: (..., action_dim)
    """
    variance = (latent_sde**2) @ (jnp.exp(log_std) ** 2)
    return 0.5 * jnp.log(variance + GSDE_EPSILON)


def gsde_noise(latent_sde: jax.Array, matrices: jax.Array) -> jax.Array:
    """Return each env's noise: its latent times its exploration matrix (SB3's `get_noise`).

    :param latent_sde: (n_envs, latent_dim)
    :param matrices: (n_envs, latent_dim, action_dim)
    :return: (n_envs, action_dim)
    """
    return jnp.einsum("ek,ekd->ed", latent_sde, matrices)


class GSDEActor(nn.Module):
    """SB3's gSDE actor: the mean of `Actor`, and a log std per latent feature and action.

    The mean's layers are made in `Actor`'s order, so one key gives both actors one mean
    network. The latent enters the std and the noise with its gradient stopped
    (SB3's `learn_features=False`).

    :ivar action_dim: the number of action dimensions
    :ivar hidden: the hidden layer widths; the last is the latent of the noise
    :ivar log_std_init: the initial log std of every matrix entry (SB3's `log_std_init`)
    """

    action_dim: int
    hidden: tuple[int, ...] = (64, 64)
    log_std_init: float = 0.0

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array, jax.Array]:
        """Return the action mean, the log std and the latent of the noise.

        :param obs: normalised observations (n, obs_dim)
        :return: the mean (n, action_dim), the log std of each state (n, action_dim), and
            the latent (n, hidden[-1]) with its gradient stopped
        """
        head = nn.Dense(self.action_dim, kernel_init=orthogonal(0.01))
        latent = mlp(obs, self.hidden)
        init = nn.initializers.constant(self.log_std_init)
        log_std = self.param("log_std", init, (self.hidden[-1], self.action_dim))
        latent_sde = jax.lax.stop_gradient(latent)
        return head(latent), gsde_log_std(latent_sde, log_std), latent_sde


class GSDEState(NamedTuple):
    """The exploration matrices of the envs of one lane.

    :ivar sample_freq: int32 scalar, steps between two draws (<= 0: at step 0 only)
    :ivar key: the PRNG key of the next draw
    :ivar matrices: (n_envs, latent_dim, action_dim)
    """

    sample_freq: jax.Array
    key: jax.Array
    matrices: jax.Array


@dataclass(frozen=True)
class GSDEMatrices:
    """The lanes' gSDE settings: one `sde_sample_freq` per branch, chosen by a traced index.

    :param sample_freqs: each branch's steps between two draws of the matrices, counted from
        the rollout's start as SB3's `collect_rollouts` does (-1: once a rollout)
    :param latent_dim: the latent's width
    :param n_dims: the number of action dimensions
    """

    sample_freqs: tuple[int, ...]
    latent_dim: int
    n_dims: int

    def init(self, key: jax.Array, n_envs: int, index: jax.Array) -> GSDEState:
        """Return the state of a training lane; its matrices are drawn at the first step.

        :param key: a PRNG key
        :param n_envs: the number of envs
        :param index: int32 scalar, the branch of `sample_freqs`
        """
        freq = jnp.asarray(self.sample_freqs, jnp.int32)[index]
        return GSDEState(freq, key, jnp.zeros((n_envs, self.latent_dim, self.n_dims)))

    def held(self, key: jax.Array, n_envs: int) -> GSDEState:
        """Return a state whose matrices are drawn at step 0 and then held, as SB3's `predict`.

        :param key: a PRNG key
        :param n_envs: the number of envs
        """
        matrices = jnp.zeros((n_envs, self.latent_dim, self.n_dims))
        return GSDEState(jnp.asarray(-1, jnp.int32), key, matrices)

    def reset(self, state: GSDEState, done: jax.Array) -> GSDEState:
        """Return the state unchanged: SB3 keeps the matrices across episode ends.

        :param state: the state
        :param done: bool (n_envs,), unused
        """
        return state

    def redraw(self, state: GSDEState, log_std: jax.Array, step: jax.Array) -> GSDEState:
        """Draw new matrices from N(0, exp(log_std)) where SB3 does, else keep them.

        :param state: the state
        :param log_std: (latent_dim, action_dim), the actor's current parameter
        :param step: the step within the rollout (or evaluation episode), from 0
        """
        freq = state.sample_freq
        due = jnp.where(freq > 0, step % jnp.maximum(freq, 1) == 0, step == 0)
        key, draw = jax.random.split(state.key)
        fresh = jnp.exp(log_std) * jax.random.normal(draw, state.matrices.shape)
        return GSDEState(freq, key, jnp.where(due, fresh, state.matrices))


class GSDEPPO(NoisyPPO):
    """NoisyPPO with SB3's gSDE in place of eps: a program of its own (actor, noise, settings).

    :ivar noise: the gSDE branches the lanes choose from (index given to `train_lane`)
    """

    noise: GSDEMatrices = struct.field(pytree_node=False, default=None)

    @classmethod
    def create_agent(cls, config: dict[str, Any], env: Any, env_params: Any) -> dict[str, Any]:
        """Build the gSDE actor and SB3's critic; pops `hidden` and `log_std_init`."""
        hidden = tuple(config.pop("hidden", (64, 64)))
        action_dim = int(env.action_space(env_params).shape[0])
        actor = GSDEActor(action_dim, hidden, float(config.pop("log_std_init", 0.0)))
        return {"actor": actor, "critic": Critic(hidden)}

    def policy(self, actor_params: Any, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        """Return the mean and the per-state log std of gSDE's Gaussian."""
        mean, log_std, _ = self.actor.apply(actor_params, obs)
        return mean, log_std

    def explore(
        self, actor_params: Any, obs: jax.Array, noise_state: GSDEState, step: jax.Array
    ) -> tuple[jax.Array, jax.Array, jax.Array, GSDEState]:
        """Redraw the matrices if due, then act with mean + latent @ the env's matrix."""
        noise_state = self.noise.redraw(noise_state, actor_params["params"]["log_std"], step)
        mean, log_std, latent_sde = self.actor.apply(actor_params, obs)
        return mean, log_std, mean + gsde_noise(latent_sde, noise_state.matrices), noise_state

    def start_rollout(self, ts: Any) -> Any:
        """Return `ts`: gSDE has no k_speed, its matrices are redrawn in `explore`."""
        return ts

    def evaluation_noise(self, ts: Any, key: jax.Array, n_envs: int) -> GSDEState:
        """Matrices drawn at the episodes' start and held, as SB3's `predict` holds them."""
        return self.noise.held(key, n_envs)
