"""The noise processes behind a noisy policy: one training stream per env, apart from evaluation.

Decides which process serves a sampling call, so evaluation never advances the training streams.
"""

from __future__ import annotations

import weakref
from collections.abc import Iterable
from typing import Any

import numpy as np

from perlin_rl.noise import NoiseProcess
from perlin_rl.noise.streams import PerEnvStreams

MISSING_RESTARTS = (
    "the noisy policy's training env does not restart its noise at episode ends; call "
    "perlin_rl.sb3.attach_noise_resets(model) after building the model yourself "
    "(PPO(NoisyActorCriticPolicy, env), SAC(NoisySACPolicy, env), PPO.load(path, env=env)) and "
    "after model.set_env(env); make_model does it"
)


class NoiseStreams(PerEnvStreams):
    """The exploration noise of a policy, one independent stream per env of the training VecEnv.

    A sampling call with a batch of ``n_envs`` observations made while the algorithm collects its
    rollout (``collecting`` is True, set by the noisy policy around the algorithm's own calls)
    takes the next step of the training process. Every other call (``predict`` on a single
    observation, an ``EvalCallback`` on another VecEnv, a user's ``predict`` between two
    ``learn``) takes its eps from a separate process of the same kind, one per batch size,
    created on first use and seeded from ``seed`` and the batch size: evaluation explores like
    training but never moves the training streams. The restart source, a
    ``perlin_rl.sb3.vec_env.NoiseResetVecEnv`` in the training env (``attach_noise_resets``),
    binds the training streams to the envs and restarts them at their episode ends; a training
    sample asked for without one raises a ValueError naming that call. A k_speed schedule
    takes the training's progress from ``NoiseProgressCallback`` at each rollout's start (every
    stream, evaluation ones too); a training sample without it raises likewise.

    It takes the arguments of ``perlin_rl.noise.streams.PerEnvStreams``.
    """

    collecting = False
    progress_callback = "perlin_rl.sb3.NoiseProgressCallback"
    # Weak, so a policy never keeps a replaced training env (and its envs) alive.
    _restarts: weakref.ref[Any] | None = None
    # Since the last gradient update: was noise drawn, did the restart source see a step.
    _drawn = False
    _stepped = False
    # The training env stepped since the last training draw: SAC's next collection call
    # (a ``predict`` without ``episode_start``) is due.
    step_pending = False

    def draw(self, batch_size: int) -> np.ndarray:
        """Return eps of shape ``(batch_size, action_dim)`` for one sampling call.

        :param batch_size: number of observations of the call
        :return: float32 standard-normal-marginal noise, one row per observation
        """
        self._drawn = True
        return self.process_for(batch_size).sample()

    def attach_restarts(self, source: Any, n_envs: int) -> None:
        """Take ``source`` (a ``NoiseResetVecEnv`` of ``n_envs`` envs) as the restart source.

        :param source: the layer of the training env that restarts these streams
        :param n_envs: its number of envs, one training stream each
        """
        self.bind(n_envs)
        self._restarts = weakref.ref(source)

    @property
    def restarts(self) -> Any:
        """The restart source attached (a ``NoiseResetVecEnv``), or None."""
        return None if self._restarts is None else self._restarts()

    def check_restarts(self) -> None:
        """Refuse a training sample while no restart source is attached.

        :raises ValueError: naming the call that attaches one
        """
        if self.restarts is None:
            raise ValueError(MISSING_RESTARTS)

    def env_stepped(self) -> None:
        """Note that the restart source stepped or reset the training env."""
        self._stepped = True
        self.step_pending = True

    def check_update(self) -> None:
        """At a gradient update: refuse if noise was drawn while the restart source saw no step.

        That is a collection on a training env that does not restart the noise (no
        ``attach_noise_resets`` after building the model by hand, or after ``set_env``).

        :raises ValueError: naming the call that attaches one
        """
        drawn, stepped = self._drawn, self._stepped
        self._drawn = self._stepped = False
        if drawn and not stepped:
            raise ValueError(MISSING_RESTARTS)

    def reset_for_call(self, batch_size: int, indices: Iterable[int]) -> None:
        """Restart, in the process that serves calls of ``batch_size``, the rows named.

        :param batch_size: number of observations of the calls
        :param indices: rows (envs) whose episode starts
        """
        self.process_for(batch_size).reset(indices)

    def process_for(self, batch_size: int) -> NoiseProcess:
        """Return the process that serves a sampling call of ``batch_size`` observations now.

        :param batch_size: number of observations of the call
        :return: the training process inside the collection window, else the evaluation
            process of that batch size (created on first use)
        """
        if self.collecting and self.training is not None and batch_size == self.training.shape[0]:
            self.check_progress_source(self.training)
            self.step_pending = False
            return self.training
        return self.eval_process(batch_size)

    def state_dict(self) -> dict[str, Any]:
        """Return the seed and the training stream's state; evaluation streams start afresh.

        :return: a picklable dict
        """
        return {
            "seed": self.seed,
            "training": None if self.training is None else self.training.state_dict(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Continue from a ``state_dict`` of streams of the same kind and parameters.

        :param state: a dict from ``state_dict``
        """
        self.seed = int(state["seed"])
        self._eval.clear()
        training = state["training"]
        self.load_progress(training)
        if training is None:
            if not self.user_process:
                self.training = None
            return
        shape = tuple(training["shape"])
        if self.training is None or self.training.shape != shape:
            self.training = self._make(shape, self.seed)
        self.training.load_state_dict(training)
