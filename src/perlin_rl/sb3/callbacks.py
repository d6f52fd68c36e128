"""Callbacks: the exploration log, the training's progress, the restarts for the RL Zoo.

``ExplorationLogCallback`` is opt-in; ``NoiseProgressCallback`` is what a k_speed schedule needs;
``AttachNoiseResets`` serves tools such as the RL Zoo, which build the model themselves.
"""

from __future__ import annotations

import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs

from perlin_rl.metrics import JerkMeter
from perlin_rl.noise.streams import ProgressFollowing
from perlin_rl.sb3.action_noise import ProcessActionNoise
from perlin_rl.sb3.vec_env import attach_noise_resets

MSJ_KEY = "rollout/action_msj"
STD_KEY = "rollout/policy_std"


def exploration_std(model: BaseAlgorithm, obs: VecEnvObs | None) -> float | None:
    """Return the mean std of the exploration at the observations ``obs`` of the training envs.

    For Gaussian policies (PPO, A2C, TRPO, SAC, with or without gSDE) it is the policy's std
    (before tanh for SAC), averaged over action dims and envs; for TD3/DDPG with a
    ``ProcessActionNoise`` it is the noise's ``sigma`` in the scaled action space. A callback
    passes the envs' last observations as SB3 hands them to it: ``self.locals["new_obs"]``
    (the locals of ``collect_rollouts``, on- and off-policy).

    :param model: the algorithm
    :param obs: one observation per env (as the VecEnv returns them), or None
    :return: the mean std, or None if there is no observation (and no ``ProcessActionNoise``)
        or no Gaussian
    """
    if isinstance(model.action_noise, ProcessActionNoise):
        return float(model.action_noise.sigma.mean())
    if obs is None:
        return None
    policy = model.policy
    tensor, _ = policy.obs_to_tensor(obs)
    with th.no_grad():
        if isinstance(policy, ActorCriticPolicy):
            distribution = policy.get_distribution(tensor)
        elif hasattr(policy, "actor") and hasattr(policy.actor, "get_action_dist_params"):
            mean, log_std, kwargs = policy.actor.get_action_dist_params(tensor)
            distribution = policy.actor.action_dist.proba_distribution(mean, log_std, **kwargs)
        else:
            return None
    return float(distribution.distribution.stddev.mean())


class ExplorationLogCallback(BaseCallback):
    """Log the smoothness and the std of the exploration: ``rollout/action_msj`` and ``policy_std``.

    Pass it to ``learn`` (``model.learn(n, callback=ExplorationLogCallback())``) for any model,
    noisy, gSDE or plain SB3. At every step it adds the executed actions to a running mean
    squared jerk (``perlin_rl.metrics.JerkMeter``, never across an episode boundary); at the end
    of each rollout it records ``rollout/action_msj`` (MSJ since the previous log dump, per env
    then averaged over envs; over the last rollout for PPO/A2C/TRPO) and ``rollout/policy_std``
    (see ``exploration_std``). Opt-in, so that training without it costs nothing.

    :param actions_are: "acceleration" (forces, torques) or "velocity", for the MSJ
    """

    def __init__(self, actions_are: str = "acceleration") -> None:
        super().__init__()
        self.actions_are = actions_are
        self._jerk: JerkMeter | None = None
        self._recorded = False

    def _init_callback(self) -> None:
        self._jerk = JerkMeter(self.training_env.num_envs, self.actions_are)
        self._recorded = False

    def _on_step(self) -> bool:
        # A dump empties the logger; what follows belongs to the next logging period.
        if self._recorded and MSJ_KEY not in self.logger.name_to_value:
            self._jerk.clear()
            self._recorded = False
        # On-policy algorithms execute the clipped actions, off-policy ones `actions`.
        executed = self.locals.get("clipped_actions", self.locals.get("actions"))
        self._jerk.update(executed, self.locals["dones"])
        return True

    def _on_rollout_end(self) -> None:
        msj = self._jerk.value()
        if msj is not None:
            self.logger.record(MSJ_KEY, msj)
            self._recorded = True
        std = exploration_std(self.model, self.locals.get("new_obs"))
        if std is not None:
            self.logger.record(STD_KEY, std)


class AttachNoiseResets(BaseCallback):
    """Call ``attach_noise_resets(model)`` when ``learn`` starts, for tools that build the model.

    The RL Zoo builds ``PPO(NoisyActorCriticPolicy, env)`` itself, so the one call a noisy
    policy needs cannot follow it; the Zoo passes the callbacks its hyper-parameters name
    (``callback: perlin_rl.sb3.AttachNoiseResets``) to ``learn``, where this one makes it.
    """

    def _init_callback(self) -> None:
        attach_noise_resets(self.model)

    def _on_step(self) -> bool:
        return True


class NoiseProgressCallback(ProgressFollowing, BaseCallback):
    """Tell the model's noise SB3's progress_remaining at each rollout's start: k_speed schedules.

    Pass it to ``learn`` (``model.learn(n, callback=NoiseProgressCallback())``, in a list with
    other callbacks) when a Perlin kind's ``k_speed`` is a schedule (``"lin_0.05_0.33"``, a
    callable of progress_remaining); without it the first training sample raises a
    ValueError naming it. At each rollout's start (every ``train_freq`` steps for SAC, TD3 and
    DDPG) it computes SB3's ``1 - num_timesteps / total_timesteps`` (``total_timesteps`` from
    ``learn``'s locals) and hands it to the noisy policy's streams (training and evaluation)
    or to the ``ProcessActionNoise``; other models are left alone.
    """
