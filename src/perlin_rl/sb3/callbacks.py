"""The callbacks ``learn`` runs for perlin-rl noise: per-env resets, the collection window, logs.

The learn hook adds them around the user's callbacks; nobody needs to pass them by hand.
"""

from __future__ import annotations

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy

from perlin_rl.sb3.action_noise import ProcessActionNoise
from perlin_rl.sb3.smoothness import RunningJerk
from perlin_rl.sb3.streams import NoiseStreams

MSJ_KEY = "rollout/action_msj"
STD_KEY = "rollout/policy_std"


def exploration_std(model: BaseAlgorithm) -> float | None:
    """Return the mean std of the exploration at the model's last observations.

    For Gaussian policies (PPO, A2C, TRPO, SAC, with or without gSDE) it is the policy's std
    (before tanh for SAC), averaged over action dims and envs; for TD3/DDPG with a
    ``ProcessActionNoise`` it is the noise's ``sigma`` in the scaled action space.

    :param model: the algorithm
    :return: the mean std, or None if the model has no observation yet or no Gaussian
    """
    if isinstance(model.action_noise, ProcessActionNoise):
        return float(model.action_noise.sigma.mean())
    if model._last_obs is None:
        return None
    policy = model.policy
    obs, _ = policy.obs_to_tensor(model._last_obs)
    with th.no_grad():
        if isinstance(policy, ActorCriticPolicy):
            distribution = policy.get_distribution(obs)
        elif hasattr(policy, "actor") and hasattr(policy.actor, "get_action_dist_params"):
            mean, log_std, kwargs = policy.actor.get_action_dist_params(obs)
            distribution = policy.actor.action_dist.proba_distribution(mean, log_std, **kwargs)
        else:
            return None
    return float(distribution.distribution.stddev.mean())


class NoiseStreamCallback(BaseCallback):
    """Reset each env's noise stream when its episode ends; log action MSJ and policy std.

    Runs first among the callbacks of ``learn``. At every step it closes the collection window
    (so the user's callbacks, e.g. ``EvalCallback``, never draw from the training streams),
    restarts the training stream of every env whose ``dones`` is True, and adds the executed
    actions to the running MSJ. At the end of each rollout it records ``rollout/action_msj``
    (MSJ of the executed actions since the previous log dump, per env then averaged over envs,
    never across an episode boundary; over the last rollout for PPO/A2C/TRPO) and
    ``rollout/policy_std`` (see ``exploration_std``).

    :param streams: the policy's noise streams, or None when the noise lives elsewhere (TD3/DDPG
        action noise, which SB3 resets itself; gSDE) and only the logs are wanted
    """

    def __init__(self, streams: NoiseStreams | None) -> None:
        super().__init__()
        self.streams = streams
        self._jerk: RunningJerk | None = None
        self._recorded = False

    def _init_callback(self) -> None:
        self._jerk = RunningJerk(self.training_env.num_envs)
        self._recorded = False

    def _close_window(self) -> None:
        if self.streams is not None:
            self.streams.collecting = False

    def _on_step(self) -> bool:
        self._close_window()
        dones = np.asarray(self.locals["dones"], dtype=bool)
        if self.streams is not None and dones.any():
            self.streams.reset_training(np.flatnonzero(dones))
        # A dump empties the logger; what follows belongs to the next logging period.
        if self._recorded and MSJ_KEY not in self.logger.name_to_value:
            self._jerk.clear()
            self._recorded = False
        # On-policy algorithms execute the clipped actions, off-policy ones `actions`.
        executed = self.locals.get("clipped_actions", self.locals.get("actions"))
        self._jerk.update(executed, dones)
        return True

    def _on_rollout_end(self) -> None:
        self._close_window()
        msj = self._jerk.value()
        if msj is not None:
            self.logger.record(MSJ_KEY, msj)
            self._recorded = True
        std = exploration_std(self.model)
        if std is not None:
            self.logger.record(STD_KEY, std)

    def _on_training_end(self) -> None:
        self._close_window()


class CollectionWindowCallback(BaseCallback):
    """Open the collection window: the algorithm's next sampling call uses the training streams.

    Runs last among the callbacks of ``learn``, at the start of each rollout and after each
    step, so the only sampling calls inside the window are the algorithm's own.

    :param streams: the policy's noise streams
    """

    def __init__(self, streams: NoiseStreams) -> None:
        super().__init__()
        self.streams = streams

    def _on_rollout_start(self) -> None:
        self.streams.collecting = True

    def _on_step(self) -> bool:
        self.streams.collecting = True
        return True
