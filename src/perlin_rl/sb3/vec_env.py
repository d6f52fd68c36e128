"""The VecEnv wrapper that restarts a noisy policy's training streams at each env's episode end.

A noisy policy puts it around the training env of the algorithm that builds it; nothing global.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from perlin_rl.sb3.streams import NoiseStreams


class NoiseResetVecEnv(VecEnvWrapper):
    """Restart the training noise of every env whose episode ends; all of them on ``reset``.

    Episode ends exist only in what the VecEnv returns, and SB3 hands a policy nothing but
    spaces, so this wrapper is where the per-env restarts happen: after a step it restarts the
    streams of the envs whose ``dones`` are True (their next step starts a new episode), and on
    ``reset`` (a ``learn`` that resets the env) it restarts every stream. It also remembers the
    observation it returned last, so that a ``predict`` on exactly that array (SAC's own
    collection call) is told apart from every other ``predict``. Steps and observations pass
    through unchanged.

    :param venv: the training VecEnv
    :param streams: the policy's noise streams, bound here to one stream per env
    """

    def __init__(self, venv: VecEnv, streams: NoiseStreams) -> None:
        super().__init__(venv)
        streams.bind(venv.num_envs)
        self.streams = streams

    def reset(self) -> VecEnvObs:
        """Reset every env and restart every training stream.

        :return: the first observations
        """
        obs = self.venv.reset()
        self.streams.reset_training()
        self.streams.training_obs = obs
        return obs

    def step_wait(self) -> VecEnvStepReturn:
        """Step the envs and restart the streams of those whose episode ended.

        :return: observations, rewards, dones and infos, unchanged
        """
        obs, rewards, dones, infos = self.venv.step_wait()
        if dones.any():
            self.streams.reset_training(np.flatnonzero(dones))
        self.streams.training_obs = obs
        return obs, rewards, dones, infos


def attach_noise_resets(model: BaseAlgorithm, streams: NoiseStreams | None = None) -> None:
    """Wrap the model's training env (if it has one) in a ``NoiseResetVecEnv`` of ``streams``.

    The noisy policies call it when an algorithm builds them (``PPO(...)``, ``PPO.load(...,
    env=env)``, ``make_model``); call it yourself after ``model.set_env(env)``, which replaces
    the wrapped env. Wrapping twice changes nothing.

    :param model: the algorithm
    :param streams: the noise streams, by default those of ``model.policy``
    """
    streams = model.policy.noise_streams if streams is None else streams
    env = model.env
    if env is None or (isinstance(env, NoiseResetVecEnv) and env.streams is streams):
        return
    model.env = NoiseResetVecEnv(env, streams)
