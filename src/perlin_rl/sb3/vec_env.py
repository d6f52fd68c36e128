"""The VecEnv layer that restarts a noisy policy's training streams at each env's episode end.

``attach_noise_resets(model)`` puts it under a model's training env; ``make_model`` calls it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvObs, VecEnvStepReturn

from perlin_rl.sb3.streams import NoiseStreams


class NoiseResetVecEnv(VecEnv):
    """Restart the training noise of every env whose episode ends; all of them on ``reset``.

    Episode ends exist only in what the VecEnv returns, and SB3 hands a policy nothing but
    spaces, so this layer is where the per-env restarts happen, for every algorithm with a
    noisy policy: after a step it restarts the streams of the envs whose ``dones`` are True
    (their next step starts a new episode), and on ``reset`` (a ``learn`` that resets the env)
    it restarts every stream. Everything else is passed to ``venv`` unchanged.

    It sits right above the base VecEnv, below every ``VecEnvWrapper`` (``VecNormalize``,
    ``VecMonitor``, ...), and is itself a plain ``VecEnv``, not a wrapper: SB3's helpers that
    walk the wrappers (``sync_envs_normalization`` of an ``EvalCallback``,
    ``unwrap_vec_normalize``) stop at it and see the chain they would see without it, so an
    evaluation env wrapped as the training env still matches it.

    :param venv: the base VecEnv of the training env
    :param streams: the policy's noise streams, bound here to one stream per env
    """

    def __init__(self, venv: VecEnv, streams: NoiseStreams) -> None:
        self.venv = venv
        self.streams = streams
        super().__init__(venv.num_envs, venv.observation_space, venv.action_space)
        self.render_mode = venv.render_mode
        streams.attach_restarts(self, venv.num_envs)

    def reset(self) -> VecEnvObs:
        """Reset every env and restart every training stream.

        :return: the first observations
        """
        obs = self.venv.reset()
        self.streams.reset_training()
        self.streams.env_stepped()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        """Pass the actions to the envs.

        :param actions: one action per env
        """
        self.venv.step_async(actions)

    def step_wait(self) -> VecEnvStepReturn:
        """Step the envs and restart the streams of those whose episode ended.

        :return: observations, rewards, dones and infos, unchanged
        """
        obs, rewards, dones, infos = self.venv.step_wait()
        if dones.any():
            self.streams.reset_training(np.flatnonzero(dones))
        self.streams.env_stepped()
        return obs, rewards, dones, infos

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seed the envs' next reset, as ``venv`` does.

        :param seed: the seed of the first env, or None
        :return: the seeds
        """
        return self.venv.seed(seed)

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        """Set the options of the envs' next reset, as ``venv`` does.

        :param options: one dict for every env, or one per env
        """
        self.venv.set_options(options)

    def close(self) -> None:
        """Close the envs."""
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        """Return the envs' RGB images, as ``venv`` does."""
        return self.venv.get_images()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Return an attribute of the envs, as ``venv`` does."""
        return self.venv.get_attr(attr_name, indices)

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set an attribute of the envs, as ``venv`` does."""
        self.venv.set_attr(attr_name, value, indices)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **kwargs: Any
    ) -> list[Any]:
        """Call a method of the envs, as ``venv`` does."""
        return self.venv.env_method(method_name, *method_args, indices=indices, **kwargs)

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        """Tell which envs are wrapped in ``wrapper_class``, as ``venv`` does."""
        return self.venv.env_is_wrapped(wrapper_class, indices)

    def __getattr__(self, name: str) -> Any:
        # Attributes of the base VecEnv (e.g. DummyVecEnv's `envs`) stay reachable.
        if name == "venv":
            raise AttributeError(name)
        return getattr(self.venv, name)


def _restart_layer(env: VecEnv) -> tuple[VecEnvWrapper | None, VecEnv]:
    """Return the innermost ``VecEnvWrapper`` of ``env`` (None if there is none) and its venv."""
    above = None
    while isinstance(env, VecEnvWrapper):
        above, env = env, env.venv
    return above, env


def attach_noise_resets(model: BaseAlgorithm) -> None:
    """Make the noise of ``model``'s noisy policy restart at each env's episode end.

    Puts a ``NoiseResetVecEnv`` of the policy's streams right above the base VecEnv of the
    model's training env (below its wrappers). ``make_model`` calls it; call it yourself after
    ``PPO(NoisyActorCriticPolicy, env)``, ``SAC(NoisySACPolicy, env)``, ``PPO.load(path,
    env=env)`` and ``model.set_env(env)`` (without it the first training sample raises a
    ValueError naming this call). Attaching twice changes nothing; a model without a training
    env is left as it is.

    :param model: an algorithm whose policy is a noisy policy
    :raises ValueError: if the model's policy is not a noisy policy
    """
    streams = getattr(model.policy, "noise_streams", None)
    if not isinstance(streams, NoiseStreams):
        raise ValueError(
            f"attach_noise_resets needs a model with a noisy policy, got a "
            f"{type(model.policy).__name__}; use NoisyActorCriticPolicy, NoisySACPolicy or "
            "make_model"
        )
    if model.env is None:
        return
    above, base = _restart_layer(model.env)
    if isinstance(base, NoiseResetVecEnv):
        if base.streams is streams:
            return
        base = base.venv
    layer = NoiseResetVecEnv(base, streams)
    if above is None:
        model.env = layer
    else:
        above.venv = layer
