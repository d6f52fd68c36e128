"""Periodic evaluation of a training run and the records of its training rollouts.

An SB3 callback: every `eval_every` steps it evaluates on separate envs; per rollout it
records the training episodes' returns and the mean squared jerk of the executed actions.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv, sync_envs_normalization

from perlin_rl.experiments.store.results_store import EvalRecord
from perlin_rl.metrics import JerkMeter
from perlin_rl.sb3.callbacks import MSJ_KEY, STD_KEY, exploration_std


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _std(values: list[float]) -> float | None:
    return float(np.std(values)) if values else None


def run_episodes(
    model: BaseAlgorithm, env: VecEnv, episodes: int, deterministic: bool, actions_are: str
) -> tuple[list[float], list[bool], float | None]:
    """Run a policy for a number of episodes on a VecEnv.

    Episodes are spread evenly over the envs (env i runs (episodes + i) // n_envs of them),
    so that short episodes are not over-represented, as in SB3's `evaluate_policy`.

    :param model: the agent
    :param env: the evaluation envs
    :param episodes: episodes in total
    :param deterministic: act with the mean of the policy instead of sampling
    :param actions_are: "acceleration" or "velocity", for the MSJ
    :return: (returns, successes, msj): one return per episode, the `is_success` of the episodes
        that report one, the MSJ of the executed actions (None if too short)
    """
    n_envs = env.num_envs
    targets = np.array([(episodes + i) // n_envs for i in range(n_envs)])
    counts = np.zeros(n_envs, dtype=np.int64)
    running = np.zeros(n_envs)
    returns: list[float] = []
    successes: list[bool] = []
    meter = JerkMeter(n_envs, actions_are)
    obs = env.reset()
    while (counts < targets).any():
        actions, _ = model.predict(obs, deterministic=deterministic)
        obs, rewards, dones, infos = env.step(actions)
        active = counts < targets
        meter.update(actions, dones, active)
        running += rewards
        for i in np.flatnonzero(dones & active):
            episode = infos[i].get("episode")
            returns.append(float(episode["r"]) if episode else float(running[i]))
            if "is_success" in infos[i]:
                successes.append(bool(infos[i]["is_success"]))
            counts[i] += 1
        running[dones] = 0.0
    return returns, successes, meter.value()


class EvaluationCallback(BaseCallback):
    """Record evaluations every `eval_every` steps and training statistics every rollout.

    An evaluation runs `episodes` episodes with the deterministic policy (return, success)
    and as many with the noisy one (return, MSJ of its executed actions), on the eval envs,
    whose observation normalisation is synced from the training envs first. There is one at
    the start, one each `eval_every` steps before `timesteps`, and one at the end: training
    stops at the first rollout boundary at or past `timesteps`, and a scheduled evaluation
    that falls in that last stretch is the final one, so a curve ends in one point. Each
    rollout adds a "train" record: the returns and successes of the training episodes that
    ended in it and the MSJ of its executed actions (also logged as `rollout/action_msj`,
    beside `rollout/policy_std`).

    :param eval_env: the evaluation envs (a VecNormalize with `training=False` and
        `norm_reward=False` when the training envs normalise)
    :param eval_every: steps between evaluations (> 0)
    :param episodes: episodes per evaluation and policy (> 0)
    :param actions_are: "acceleration" or "velocity", for the MSJ
    :param timesteps: the training budget `learn` was given (None: no budget, evaluate on
        schedule until the end)
    """

    def __init__(
        self,
        eval_env: VecEnv,
        eval_every: int,
        episodes: int,
        actions_are: str,
        timesteps: int | None = None,
    ) -> None:
        super().__init__()
        self.timesteps = timesteps
        self.eval_env = eval_env
        self.eval_every = eval_every
        self.episodes = episodes
        self.actions_are = actions_are
        self.records: list[EvalRecord] = []
        self._next_eval = 0
        self._last_eval = -1
        self._episode_returns: list[float] = []
        self._episode_successes: list[bool] = []
        self._meter: JerkMeter | None = None

    def _evaluate(self) -> None:
        sync_envs_normalization(self.training_env, self.eval_env)
        returns, successes, _ = run_episodes(
            self.model, self.eval_env, self.episodes, True, self.actions_are
        )
        noisy_returns, _, msj = run_episodes(
            self.model, self.eval_env, self.episodes, False, self.actions_are
        )
        self.records.append(
            EvalRecord(
                timestep=self.num_timesteps,
                kind="eval",
                return_mean=_mean(returns),
                return_std=_std(returns),
                stochastic_return_mean=_mean(noisy_returns),
                success_rate=_mean([float(s) for s in successes]),
                msj=msj,
                episodes=len(returns),
            )
        )
        self._last_eval = self.num_timesteps
        while self._next_eval <= self.num_timesteps:
            self._next_eval += self.eval_every

    def _on_training_start(self) -> None:
        self._meter = JerkMeter(self.training_env.num_envs, self.actions_are)
        self._evaluate()

    def _on_step(self) -> bool:
        dones = self.locals["dones"]
        self._meter.update(self.locals["clipped_actions"], dones)
        for i in np.flatnonzero(dones):
            info = self.locals["infos"][i]
            if "episode" in info:
                self._episode_returns.append(float(info["episode"]["r"]))
            if "is_success" in info:
                self._episode_successes.append(bool(info["is_success"]))
        before_end = self.timesteps is None or self.num_timesteps < self.timesteps
        if self.num_timesteps >= self._next_eval and before_end:
            self._evaluate()
        return True

    def _on_rollout_end(self) -> None:
        msj = self._meter.value()
        if msj is not None:
            self.logger.record(MSJ_KEY, msj)
        std = exploration_std(self.model, self.locals.get("new_obs"))
        if std is not None:
            self.logger.record(STD_KEY, std)
        self.records.append(
            EvalRecord(
                timestep=self.num_timesteps,
                kind="train",
                return_mean=_mean(self._episode_returns),
                return_std=_std(self._episode_returns),
                stochastic_return_mean=None,
                success_rate=_mean([float(s) for s in self._episode_successes]),
                msj=msj,
                episodes=len(self._episode_returns),
            )
        )
        self._episode_returns.clear()
        self._episode_successes.clear()
        self._meter.clear()

    def _on_training_end(self) -> None:
        if self._last_eval != self.num_timesteps:
            self._evaluate()
