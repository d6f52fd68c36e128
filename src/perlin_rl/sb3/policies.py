"""Drop-in SB3 policies whose Gaussian exploration draws eps from a perlin-rl noise process.

``NoisyActorCriticPolicy`` serves PPO, A2C and TRPO; ``NoisySACPolicy`` serves SAC.
"""

from __future__ import annotations

import inspect
import math
import pickle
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

from perlin_rl.noise import NoiseProcess
from perlin_rl.sb3.distributions import (
    NoisyDiagGaussianDistribution,
    NoisySquashedDiagGaussianDistribution,
    SoftplusStd,
    check_std,
)
from perlin_rl.sb3.streams import NoiseStreams


def check_box_action_space(action_space: spaces.Space) -> None:
    """Raise ValueError unless ``action_space`` is a continuous Box.

    :param action_space: the action space of the env
    """
    if not isinstance(action_space, spaces.Box):
        raise ValueError(
            f"exploration noise needs a continuous Box action space, got {action_space}; "
            "Discrete, MultiDiscrete, MultiBinary and Dict action spaces have no Gaussian to "
            "perturb"
        )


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
    """What both noisy policies share: the noise streams, their saving, evaluation resets.

    The streams' state travels in the policy's ``state_dict`` (``_extra_state``), so
    ``model.save`` / ``load`` and ``policy.save`` / ``load`` keep it, and it loads with
    ``torch.load(weights_only=True)`` because it is stored as a byte tensor.
    """

    noise: str | NoiseProcess
    noise_kwargs: dict[str, Any] | None
    noise_streams: NoiseStreams
    action_space: spaces.Space
    std: str

    def _build_noise_streams(
        self, noise: str | NoiseProcess, noise_kwargs: dict[str, Any] | None
    ) -> NoiseStreams:
        """Create the streams once the networks exist (so their init is plain SB3's)."""
        self.noise = noise
        self.noise_kwargs = noise_kwargs
        action_dim = get_action_dim(self.action_space)
        self.noise_streams = NoiseStreams(noise, noise_kwargs, action_dim, seed=_noise_seed())
        return self.noise_streams

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()  # type: ignore[misc]
        data.update(noise=self.noise, noise_kwargs=self.noise_kwargs, std=self.std)
        return data

    def get_extra_state(self) -> th.Tensor:
        """Return the streams' state as a byte tensor for the policy's ``state_dict``."""
        payload = pickle.dumps(self.noise_streams.state_dict())
        return th.frombuffer(bytearray(payload), dtype=th.uint8)

    def set_extra_state(self, state: th.Tensor) -> None:
        """Restore the streams' state written by ``get_extra_state``.

        :param state: the byte tensor from a ``state_dict``
        """
        self.noise_streams.load_state_dict(pickle.loads(state.cpu().numpy().tobytes()))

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
        return super().predict(observation, state, episode_start, deterministic)  # type: ignore[misc]


class NoisyActorCriticPolicy(NoisyPolicyMixin, ActorCriticPolicy):
    """SB3's ``ActorCriticPolicy`` (PPO, A2C, TRPO) with eps from a noise process.

    Actions are ``mean + std * eps`` with eps from ``noise``, one stream per env; everything else
    (networks, log_prob, entropy, KL, ``log_std``) is SB3's. Use it the SB3 way,
    ``PPO(NoisyActorCriticPolicy, env, policy_kwargs={"noise": "perlin"})``, or via
    ``make_model``; in both, ``learn`` resets each env's stream at its episode end.
    ``std="softplus"`` replaces SB3's state-independent ``log_std`` by the published code's
    per-state std (``SoftplusStd``, starting at ``exp(log_std_init)``; with ``ortho_init`` its
    layer gets the action head's gain 0.01, so the start is the same in every state).

    :param observation_space: observation space
    :param action_space: action space, a continuous Box
    :param lr_schedule: learning rate schedule
    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS`` or a process of shape
        ``(n_envs, action_dim)``
    :param noise_kwargs: keyword arguments of the kind, e.g. ``{"k_speed": 0.33}`` for perlin
        (how fast the noise changes per step; smaller is smoother)
    :param use_sde: must be False, the noise replaces gSDE
    :param std: "sb3" (one learned ``log_std`` per action dim) or "softplus" (a std per state,
        ``softplus(Linear(latent) + exp(log_std_init))``, the published code's default)
    :param kwargs: every other ``ActorCriticPolicy`` argument (net_arch, log_std_init, ...)
    """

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
        # Set before SB3's constructor, whose `_build` reads it.
        self.std = check_std(std)
        super().__init__(observation_space, action_space, lr_schedule, use_sde=False, **kwargs)
        streams = self._build_noise_streams(noise, noise_kwargs)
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


class NoisySACPolicy(NoisyPolicyMixin, SACPolicy):
    """SB3's ``SACPolicy`` whose actor explores with eps from a noise process.

    Action selection returns ``tanh(mean + std * eps)``; the actor loss and the target keep
    SB3's white reparameterised draws on the replay batch. Use it the SB3 way,
    ``SAC(NoisySACPolicy, env, policy_kwargs={"noise": "perlin"})``, or via ``make_model``.
    ``std="softplus"`` makes the actor's log-std head the published code's per-state
    ``log(softplus(Linear(latent) + exp(log_std_init)))``; SB3's clamp of the log std to
    [-20, 2] stays. SB3's SAC default ``log_std_init=-3`` starts that std at 0.05: pass
    ``log_std_init=0`` for the paper's initial std 1.0.

    :param observation_space: observation space
    :param action_space: action space, a continuous Box
    :param lr_schedule: learning rate schedule
    :param noise: a kind of ``perlin_rl.noise.NOISE_KINDS`` or a process of shape
        ``(n_envs, action_dim)``
    :param noise_kwargs: keyword arguments of the kind, e.g. ``{"k_speed": 0.33}`` for perlin
    :param use_sde: must be False, the noise replaces gSDE
    :param std: "sb3" (SB3's linear log-std head) or "softplus" (the published per-state std)
    :param kwargs: every other ``SACPolicy`` argument (net_arch, log_std_init, ...)
    """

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
        # Set before SB3's constructor, whose `_build` calls `make_actor`.
        self.std = check_std(std)
        super().__init__(observation_space, action_space, lr_schedule, use_sde=False, **kwargs)
        streams = self._build_noise_streams(noise, noise_kwargs)
        self.actor.action_dist = NoisySquashedDiagGaussianDistribution(streams.action_dim, streams)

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
    if noise == "gsde" and own:
        raise ValueError(
            f"policy argument {own[0]!r} is one of the noisy policy's and gsde runs SB3's own "
            "policy; move the gsde arm to a sweep of its own"
        )
