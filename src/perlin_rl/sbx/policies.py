"""sbx policies whose Gaussian exploration draws eps from a perlin-rl noise process.

``NoisyPPOPolicy`` serves sbx's PPO, ``NoisySACPolicy`` its SAC; the jitted samplers take eps.
"""

from __future__ import annotations

from typing import Any

import jax
import numpy as np
from gymnasium import spaces
from sbx.common.policies import BaseJaxPolicy
from sbx.ppo.policies import PPOPolicy
from sbx.sac.policies import SACPolicy
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.type_aliases import Schedule

from perlin_rl.envs.spaces import check_box_action_space
from perlin_rl.noise import NoiseProcess
from perlin_rl.sbx.streams import NoiseStreams


class _NoiseStreamsInit:
    """The constructor the noisy sbx policies share; it comes before sbx's policy in the MRO."""

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        noise: str | NoiseProcess = "perlin",
        noise_kwargs: dict[str, Any] | None = None,
        noise_seed: int | None = None,
        use_sde: bool = False,
        **kwargs: Any,
    ) -> None:
        """Check the action space, build sbx's policy without gSDE, then the noise streams.

        :param observation_space: observation space
        :param action_space: action space, a continuous Box
        :param lr_schedule: learning rate schedule
        :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS`` or a process of shape
            ``(n_envs, action_dim)``
        :param noise_kwargs: keyword arguments of the kind
        :param noise_seed: seed of the noise, by default drawn from numpy's global generator
        :param use_sde: must be False
        :param kwargs: every other argument of sbx's policy
        """
        check_box_action_space(action_space)
        if use_sde:
            raise ValueError(
                "use_sde=True cannot be combined with a noisy sbx policy, which replaces the "
                "exploration noise; sbx has no gSDE of its own to fall back on"
            )
        super().__init__(observation_space, action_space, lr_schedule, use_sde=False, **kwargs)  # type: ignore[call-arg]
        # Unseeded, the seed comes from numpy's global generator, which sbx seeds with the
        # model's seed (set_random_seed) before it builds the policy.
        seed = int(np.random.randint(0, 2**31 - 1)) if noise_seed is None else int(noise_seed)
        self.noise_streams = NoiseStreams(noise, noise_kwargs, get_action_dim(action_space), seed)


@jax.jit
def sample_gaussian_all(
    actor_state: Any, vf_state: Any, observations: jax.Array, eps: jax.Array
) -> tuple[jax.Array, jax.Array, jax.Array]:
    """PPO's collection step with the standard-normal draw ``eps`` handed in.

    :param actor_state: the actor's train state (a diagonal Gaussian head)
    :param vf_state: the critic's train state
    :param observations: ``(n_envs, obs_dim)``
    :param eps: ``(n_envs, action_dim)``
    :return: the actions ``mean + std * eps``, their log-probabilities and the values
    """
    dist = actor_state.apply_fn(actor_state.params, observations)
    actions = dist.mean() + dist.stddev() * eps
    values = vf_state.apply_fn(vf_state.params, observations).flatten()
    return actions, dist.log_prob(actions), values


@jax.jit
def sample_gaussian(actor_state: Any, observations: jax.Array, eps: jax.Array) -> jax.Array:
    """Return a stochastic action of a diagonal Gaussian head, ``mean + std * eps``.

    :param actor_state: the actor's train state
    :param observations: ``(batch, obs_dim)``
    :param eps: ``(batch, action_dim)``
    """
    dist = actor_state.apply_fn(actor_state.params, observations)
    return dist.mean() + dist.stddev() * eps


@jax.jit
def sample_squashed(actor_state: Any, observations: jax.Array, eps: jax.Array) -> jax.Array:
    """Return a stochastic action of SAC's squashed Gaussian head, ``tanh(mean + std * eps)``.

    :param actor_state: the actor's train state
    :param observations: ``(batch, obs_dim)``
    :param eps: ``(batch, action_dim)``
    """
    dist = actor_state.apply_fn(actor_state.params, observations)
    base = dist.distribution
    return dist.bijector.forward(base.mean() + base.stddev() * eps)


class NoisyPPOPolicy(_NoiseStreamsInit, PPOPolicy):
    """sbx's PPO policy whose Gaussian draws eps from ``noise``, one stream per env.

    PPO's collection calls ``predict_all``: there the training streams give eps. A stochastic
    ``predict`` (evaluation) takes eps from streams of its own; a deterministic one is the mean,
    noise-free. Pass ``env`` through ``make_model`` (or ``attach_noise_resets``) so that each
    env's stream restarts at its episode end.

    :param observation_space: observation space
    :param action_space: action space, a continuous Box
    :param lr_schedule: learning rate schedule
    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS`` or a process of shape
        ``(n_envs, action_dim)``
    :param noise_kwargs: keyword arguments of the kind, e.g. ``{"k_speed": 0.33}``
    :param noise_seed: seed of the noise, by default drawn from numpy's global generator
        (seeded by sbx with the model's seed)
    :param use_sde: must be False
    :param kwargs: every other argument of sbx's ``PPOPolicy`` (net_arch, log_std_init, ...)
    """

    def predict_all(
        self, observation: np.ndarray, key: jax.Array
    ) -> tuple[jax.Array, jax.Array, jax.Array]:
        """Collect one step: actions from the training streams, log-probabilities and values.

        :param observation: ``(n_envs, obs_dim)``
        :param key: sbx's PRNG key, unused (the noise gives eps)
        :return: actions, log-probabilities, values
        """
        self.noise_streams.bind(observation.shape[0])
        eps = self.noise_streams.training_eps()
        return sample_gaussian_all(self.actor_state, self.vf_state, observation, eps)

    def _predict(self, observation: np.ndarray, deterministic: bool = False) -> np.ndarray:  # type: ignore[override]
        if deterministic:
            return BaseJaxPolicy.select_action(self.actor_state, observation)
        eps = self.noise_streams.eval_eps(observation.shape[0])
        return sample_gaussian(self.actor_state, observation, eps)


class NoisySACPolicy(_NoiseStreamsInit, SACPolicy):
    """sbx's SAC policy whose squashed Gaussian draws eps from ``noise``, one stream per env.

    SAC collects through ``predict(last_obs)``: a stochastic ``predict`` on the very array the
    training env returned last (``NoiseResetVecEnv`` records it) takes the training streams'
    eps, any other stochastic ``predict`` takes eps from streams of its own, a deterministic
    one is ``tanh(mean)``, noise-free. The critic's and actor's updates keep sbx's white
    draws: the noise shapes what is collected, as in the SB3 drop-in.

    :param observation_space: observation space
    :param action_space: action space, a continuous Box
    :param lr_schedule: learning rate schedule
    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS`` or a process of shape
        ``(n_envs, action_dim)``
    :param noise_kwargs: keyword arguments of the kind, e.g. ``{"k_speed": 0.33}``
    :param noise_seed: seed of the noise, by default drawn from numpy's global generator
        (seeded by sbx with the model's seed)
    :param use_sde: must be False
    :param kwargs: every other argument of sbx's ``SACPolicy`` (net_arch, ...)
    """

    # Set by ``predict``: this call is the off-policy algorithm's collection call.
    _collecting = False

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Return actions; the collection call on the training env's last observation explores.

        :param observation: the observation(s)
        :param state: unused (no recurrent state)
        :param episode_start: unused
        :param deterministic: True for ``tanh(mean)``, noise-free
        :return: the actions and ``state``
        """
        streams = self.noise_streams
        self._collecting = streams.training_obs is not None and observation is streams.training_obs
        try:
            return super().predict(observation, state, episode_start, deterministic)
        finally:
            self._collecting = False

    def _predict(self, observation: np.ndarray, deterministic: bool = False) -> np.ndarray:  # type: ignore[override]
        if deterministic:
            return BaseJaxPolicy.select_action(self.actor_state, observation)
        streams = self.noise_streams
        if self._collecting and observation.shape[0] == streams.n_envs:
            eps = streams.training_eps()
        else:
            eps = streams.eval_eps(observation.shape[0])
        return sample_squashed(self.actor_state, observation, eps)
