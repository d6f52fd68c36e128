"""The VecEnv wrapper that restarts an sbx policy's training noise at each env's episode end.

``make_model`` puts it around the model's training env; nothing global changes.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from perlin_rl.sbx.streams import NoiseStreams


class NoiseResetVecEnv(VecEnvWrapper):
    """Restart the training noise of every env whose episode ends; all of them on ``reset``.

    Episode ends exist only in what the VecEnv returns, so this wrapper is where the per-env
    restarts happen: after a step it restarts the streams of the envs whose ``dones`` are True
    (their next step starts a new episode), on ``reset`` every stream. It also remembers the
    observation it returned last, so that a ``predict`` on exactly that array (the off-policy
    algorithms' own collection call) is told apart from every other ``predict``. Steps and
    observations pass through unchanged.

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


def attach_noise_resets(model: Any) -> None:
    """Wrap an sbx model's training env in a ``NoiseResetVecEnv`` of its policy's streams.

    ``make_model`` does it; call it yourself after ``SAC.load(path, env=env)`` or
    ``model.set_env(env)``, which put a new env in place. Wrapping twice changes nothing; a
    model whose policy has no noise streams (TD3, DDPG: SB3 restarts their action noise) is
    left alone.

    :param model: the sbx algorithm
    """
    streams = getattr(model.policy, "noise_streams", None)
    env = model.env
    if streams is None or env is None:
        return
    if isinstance(env, NoiseResetVecEnv) and env.streams is streams:
        return
    model.env = NoiseResetVecEnv(env, streams)
