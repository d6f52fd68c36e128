"""Drop-in SB3 policies whose Gaussian exploration draws eps from a perlin-rl noise process.

``NoisyActorCriticPolicy`` serves PPO, A2C and TRPO; ``NoisySACPolicy`` serves SAC.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping
from functools import partial
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.type_aliases import Schedule
from stable_baselines3.sac.policies import Actor, SACPolicy

from perlin_rl.envs.spaces import check_box_action_space
from perlin_rl.noise import GSDE, NoiseProcess
from perlin_rl.policy_std import check_std
from perlin_rl.sb3.distributions import (
    NoisyDiagGaussianDistribution,
    NoisySquashedDiagGaussianDistribution,
    SoftplusStd,
)
from perlin_rl.sb3.noise_state import decode_streams_state, encode_streams_state
from perlin_rl.sb3.streams import NoiseStreams


def check_no_sde(use_sde: bool) -> None:
    """Raise ValueError if gSDE was asked for together with a noisy policy.

    :param use_sde: the ``use_sde`` flag the algorithm passes to its policy
    """
    if use_sde:
        raise ValueError(
            "use_sde=True cannot be combined with a noisy policy, which replaces the exploration "
            "noise; use make_model(..., noise='gsde') or the plain SB3 policy for gSDE"
        )


def _noise_seed() -> int:
    """Draw the noise seed from torch's global generator, which SB3 seeds with the model's seed.

    Drawn after the networks are built, so their initialisation is the one of plain SB3.
    """
    return int(th.randint(0, 2**31 - 1, (1,)).item())


class NoisyPolicyMixin:
    """What both noisy policies share: the checks, the noise streams, their saving, evaluation.

    Each env's training stream restarts at its episode end through the restart source that
    ``perlin_rl.sb3.attach_noise_resets(model)`` puts under the training env's wrappers (a
    ``NoiseResetVecEnv``, which sees the ``dones``); ``make_model`` calls it, and a model built
    the SB3 way (``PPO(NoisyActorCriticPolicy, env)``) needs that one call. A training sample
    without it raises a ValueError naming the call: PPO, A2C and TRPO at their first
    collection step, SAC (whose collection is a ``predict``, told apart by the restart source)
    at its first gradient update. No other model and nothing in SB3 changes. The streams'
    state travels in the policy's ``state_dict`` (``_extra_state``) as plain tensors and JSON,
    so ``model.save`` / ``load`` and ``policy.save`` / ``load`` keep it, and
    ``torch.load(weights_only=True)`` of it can run
    no code.

    :param observation_space: observation space
    :param action_space: action space, a continuous Box
    :param lr_schedule: learning rate schedule
    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS`` or a process of shape
        ``(n_envs, action_dim)``
    :param noise_kwargs: keyword arguments of the kind, e.g. ``{"k_speed": 0.33}`` for perlin
        (how fast the noise changes per step; smaller is smoother)
    :param use_sde: must be False, the noise replaces gSDE
    :param std: "sb3" (SB3's std: one learned ``log_std`` per action dim for PPO, the linear
        log-std head for SAC) or "softplus" (a std per state, ``softplus(Linear(latent) +
        exp(log_std_init))``, the published code's default)
    :param kwargs: every other argument of the SB3 policy (net_arch, log_std_init, ...)
    """

    noise_streams: NoiseStreams
    action_space: spaces.Space
    std: str

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        noise: str | NoiseProcess = "perlin",
        noise_kwargs: dict[str, Any] | None = None,
        use_sde: bool = False,
        std: str = "sb3",
        **kwargs: Any,
    ) -> None:
        check_box_action_space(action_space)
        check_no_sde(use_sde)
        # Set before SB3's constructor, whose `_build` (and SAC's `make_actor`) reads it.
        self.std = check_std(std)
        super().__init__(observation_space, action_space, lr_schedule, use_sde=False, **kwargs)  # type: ignore[call-arg]
        self.noise = noise
        self.noise_kwargs = noise_kwargs
        # Built once the networks exist, so their initialisation is plain SB3's.
        action_dim = get_action_dim(action_space)
        self.noise_streams = NoiseStreams(noise, noise_kwargs, action_dim, seed=_noise_seed())
        self._use_noise_streams(self.noise_streams)

    def _collects(self, episode_start: np.ndarray | None) -> bool:
        """Tell whether a ``predict`` is the algorithm's own collection call."""
        return False

    def set_training_mode(self, mode: bool) -> None:
        """SB3's ``set_training_mode``; the algorithms' ``train`` calls it with True per update.

        At an update it checks that the noise drawn since the last one came from a collection
        on the training env the restart source wraps.

        :param mode: True for training mode
        :raises ValueError: if noise was drawn but the restart source saw no env step
        """
        if mode:
            self.noise_streams.check_update()
        super().set_training_mode(mode)  # type: ignore[misc]

    def _use_noise_streams(self, streams: NoiseStreams) -> None:
        """Put the distribution that draws from ``streams`` in place of SB3's."""
        raise NotImplementedError

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()  # type: ignore[misc]
        data.update(noise=self.noise, noise_kwargs=self.noise_kwargs, std=self.std)
        return data

    def get_extra_state(self) -> dict[str, Any]:
        """Return the streams' state for the policy's ``state_dict``: JSON and plain tensors."""
        return encode_streams_state(self.noise_streams)

    def set_extra_state(self, state: Any) -> None:
        """Restore the streams' state written by ``get_extra_state``, after checking all of it.

        :param state: the ``_extra_state`` entry of a ``state_dict``
        :raises ValueError: if it is not a state of these streams' kind, parameters and shape
        """
        self.noise_streams.load_state_dict(decode_streams_state(state, self.noise_streams))

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """SB3's ``predict``; rows whose ``episode_start`` is True restart their noise stream.

        ``evaluate_policy`` passes ``episode_start``, so a stochastic evaluation restarts the
        noise of each evaluation env at its episode start. ``deterministic=True`` returns the
        mean and consumes no noise.

        :param observation: the input observation
        :param state: the last hidden states (unused by these feed-forward policies)
        :param episode_start: which rows start an episode
        :param deterministic: whether to return the mean action
        :return: the actions and the (unchanged) state
        """
        if episode_start is not None and not deterministic:
            starts = np.asarray(episode_start, dtype=bool).reshape(-1)
            if starts.any():
                self.noise_streams.reset_for_call(starts.size, np.flatnonzero(starts))
        self.noise_streams.collecting = self._collects(episode_start)
        try:
            return super().predict(observation, state, episode_start, deterministic)  # type: ignore[misc]
        finally:
            self.noise_streams.collecting = False


class NoisyActorCriticPolicy(NoisyPolicyMixin, ActorCriticPolicy):
    """SB3's ``ActorCriticPolicy`` (PPO, A2C, TRPO) with eps from a noise process.

    Actions are ``mean + std * eps`` with eps from ``noise``, one stream per env; everything else
    (networks, log_prob, entropy, KL, ``log_std``) is SB3's. Use it the SB3 way,
    ``PPO(NoisyActorCriticPolicy, env, policy_kwargs={"noise": "perlin"})`` followed by
    ``attach_noise_resets(model)``, or via ``make_model``; in both, each env's stream restarts
    at its episode end. ``forward`` (which
    SB3 calls only to collect rollouts) draws from the training streams; ``predict`` from
    evaluation streams. ``std="softplus"`` replaces SB3's state-independent ``log_std`` by the
    published code's per-state std (``SoftplusStd``, starting at ``exp(log_std_init)``; with
    ``ortho_init`` its layer gets the action head's gain 0.01, so the start is the same in
    every state). Parameters: those of ``NoisyPolicyMixin``.
    """

    def _use_noise_streams(self, streams: NoiseStreams) -> None:
        self.action_dist = NoisyDiagGaussianDistribution(streams.action_dim, streams)

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        if self.std == "sb3":
            return
        del self.log_std
        self.std_net = SoftplusStd(
            self.mlp_extractor.latent_dim_pi,
            get_action_dim(self.action_space),
            math.exp(self.log_std_init),
        )
        if self.ortho_init:
            self.std_net.apply(partial(self.init_weights, gain=0.01))
        self.optimizer = self.optimizer_class(  # type: ignore[call-arg]
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def _get_action_dist_from_latent(self, latent_pi: th.Tensor) -> Distribution:
        if self.std == "sb3":
            return super()._get_action_dist_from_latent(latent_pi)
        mean_actions = self.action_net(latent_pi)
        return self.action_dist.proba_distribution(mean_actions, self.std_net(latent_pi))

    def forward(
        self, obs: th.Tensor, deterministic: bool = False
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        """SB3's ``forward``, its noise drawn from the training streams (rollout collection).

        :param obs: the observations of the training envs
        :param deterministic: whether to return the mean action
        :return: actions, values and log probabilities of the actions
        :raises ValueError: if no restart source is attached (``attach_noise_resets``)
        """
        if not deterministic:
            self.noise_streams.check_restarts()
        self.noise_streams.collecting = True
        try:
            return super().forward(obs, deterministic)
        finally:
            self.noise_streams.collecting = False


class NoisySACPolicy(NoisyPolicyMixin, SACPolicy):
    """SB3's ``SACPolicy`` whose actor explores with eps from a noise process.

    Action selection returns ``tanh(mean + std * eps)``; the actor loss and the target keep
    SB3's white reparameterised draws on the replay batch. Use it the SB3 way,
    ``SAC(NoisySACPolicy, env, policy_kwargs={"noise": "perlin"})`` followed by
    ``attach_noise_resets(model)``, or via ``make_model``. SAC collects through ``predict``: a
    stochastic ``predict`` of ``n_envs`` rows without ``episode_start``, the first after a step
    (or reset) of the training env, is its collection call and draws from the training
    streams; every other ``predict`` (``evaluate_policy`` passes ``episode_start``) from the
    evaluation streams. Parameters: those of ``NoisyPolicyMixin``.
    """

    def _use_noise_streams(self, streams: NoiseStreams) -> None:
        self.actor.action_dist = NoisySquashedDiagGaussianDistribution(streams.action_dim, streams)

    def _collects(self, episode_start: np.ndarray | None) -> bool:
        # SAC's `_sample_action` calls `predict(obs, deterministic=False)` once per env step
        # and passes no `episode_start`; `evaluate_policy` (so every `EvalCallback`) passes it.
        streams = self.noise_streams
        return episode_start is None and streams.restarts is not None and streams.step_pending

    def make_actor(self, features_extractor: Any = None) -> Actor:
        """SB3's actor; with ``std="softplus"`` its log-std head is a ``SoftplusStd``.

        :param features_extractor: the features extractor to share, as in SB3
        :return: the actor
        """
        actor = super().make_actor(features_extractor)
        if self.std == "softplus":
            head = actor.log_std
            actor.log_std = SoftplusStd(  # type: ignore[assignment]
                head.in_features, head.out_features, math.exp(self.actor_kwargs["log_std_init"])
            ).to(self.device)
        return actor


def noisy_policy_arguments() -> tuple[str, ...]:
    """Return the arguments the noisy policy adds to SB3's ``ActorCriticPolicy``.

    :return: the names, e.g. ``("noise", "noise_kwargs", "std")``
    """
    sb3 = inspect.signature(ActorCriticPolicy).parameters
    names = inspect.signature(NoisyActorCriticPolicy).parameters
    return tuple(p for p in names if p not in sb3 and p != "kwargs")


def check_policy_kwargs(noise: str, policy_kwargs: Mapping[str, Any]) -> None:
    """Check the noisy policy's ``std`` and refuse its arguments for gSDE's plain SB3 policy.

    :param noise: the noise kind of the run (``"gsde"`` runs SB3's own policy)
    :param policy_kwargs: the policy arguments of the run
    :raises ValueError: naming the bad value or argument
    """
    if "std" in policy_kwargs:
        check_std(policy_kwargs["std"])
    own = [key for key in policy_kwargs if key in noisy_policy_arguments()]
    if noise == GSDE and own:
        raise ValueError(
            f"policy argument {own[0]!r} is one of the noisy policy's and gsde runs SB3's own "
            "policy; move the gsde arm to a sweep of its own"
        )
