"""`n` envs of a `dmc` task on dm_control itself, with the interface of envpool's `DmcPool`.

The jax engine steps a DMC task here when envpool's port does not follow dm_control's law
(`DM_CONTROL_TASKS`): these are the gymnasium envs SB3 trains on (`make_single_env`), with
MuJoCo's Python bindings, so the task has the same physics in both engines. The envs live in
worker processes (`perlin_rl.envs.host_workers`), each holding the envs of its rows (a pool's
calls split its rows between the workers alike). The finger tasks' steps skip the gymnasium
and dm_env layers (`perlin_rl.envs.finger_steps`), with the same numbers.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from perlin_rl.envs.dmc_pool import check_dmc_task
from perlin_rl.envs.finger_steps import FINGER_TASKS, FingerSteps
from perlin_rl.envs.host_workers import HostWorkers


class DmControlEnvs:
    """A batch step of gymnasium envs of one `dmc` task: row `i` of every call is env `i`.

    The first call builds one env per row, each seeded by its row's seed at its first reset
    (seeds may repeat: same-seed lanes of different noises share their envs' resets). A reset
    row starts its env's next episode; a step row steps it, and an episode that ends starts
    the next one at once (the final observation is handed back apart), as envpool's pool does.

    :param task: a task of the `dmc` suite
    """

    def __init__(self, task: str) -> None:
        check_dmc_task(task)
        self.task = task
        self._envs: list[gym.Env] = []
        self._steps: list[FingerSteps | None] = []
        self._seeded: list[bool] = []

    def _build(self, seeds: list[int]) -> None:
        from perlin_rl.envs.factory import make_single_env

        if not self._envs:
            self._envs = [make_single_env(f"dmc/{self.task}", seed) for seed in seeds]
            fast = self.task in FINGER_TASKS
            self._steps = [FingerSteps(env) if fast else None for env in self._envs]
            self._seeded = [False] * len(seeds)
        elif len(seeds) != len(self._envs):
            raise ValueError(
                f"a call of {len(seeds)} rows for {len(self._envs)} envs: a pool's calls "
                "hand over the same envs in the same order"
            )

    def __call__(
        self, seeds: np.ndarray, resets: np.ndarray, actions: np.ndarray
    ) -> tuple[np.ndarray, ...]:
        """Reset or step each row's env.

        :param seeds: (rows,) each row's env's seed, taken at its first reset
        :param resets: (rows,) True: start the env's next episode; False: step it
        :param actions: (rows, action_dim) the actions of the step rows
        :return: obs (the next episode's first where one ended), reward, terminated,
            truncated and the step's own final observation, each with the rows first
        """
        self._build([int(seed) for seed in seeds])
        obs, final = [], []
        reward = np.zeros(len(seeds))
        terminated = np.zeros(len(seeds), bool)
        truncated = np.zeros(len(seeds), bool)
        for row, (env, steps) in enumerate(zip(self._envs, self._steps, strict=True)):
            if resets[row]:
                first = self._reset(row, int(seeds[row]))
                obs.append(first)
                final.append(first)
                continue
            action = actions[row].astype(np.float32)
            if steps is None:
                last, r, term, trunc, _ = env.step(action)
            else:
                last, r, term, trunc = steps.step(action)
            reward[row], terminated[row], truncated[row] = r, term, trunc
            final.append(last)
            obs.append(self._reset(row, int(seeds[row])) if term or trunc else last)
        return (
            np.asarray(obs, np.float64).reshape(len(seeds), -1),
            reward,
            terminated,
            truncated,
            np.asarray(final, np.float64).reshape(len(seeds), -1),
        )

    def _reset(self, row: int, seed: int) -> np.ndarray:
        """Start row `row`'s env's next episode (its first with `seed`); return its observation."""
        if self._seeded[row]:
            first, _ = self._envs[row].reset()
        else:
            first, _ = self._envs[row].reset(seed=seed)
            self._seeded[row] = True
        steps = self._steps[row]
        if steps is not None:
            steps.started()
        return first

    def close(self) -> None:
        """Close every env."""
        for env in self._envs:
            env.close()
        self._envs, self._steps, self._seeded = [], [], []


class DmControlPool:
    """`n` envs of one `dmc` task on dm_control, each with its own seed (as `DmcPool`).

    :param task: a task of the `dmc` suite
    :param seeds: each env's seed (its reset states are a function of it alone)
    :param processes: the worker processes that step the envs; 0 steps them in this process
    :raises ValueError: a task the suite does not hold
    """

    def __init__(self, task: str, seeds: list[int], processes: int = 0) -> None:
        check_dmc_task(task)
        self.task = task
        self.n = len(seeds)
        self._seeds = np.asarray(seeds, np.int64)
        self._step: Any = (
            HostWorkers(f"{__name__}:{DmControlEnvs.__name__}", processes, task=task)
            if processes
            else DmControlEnvs(task)
        )
        self._no_actions = np.zeros((self.n, 0))

    def reset(self) -> np.ndarray:
        """Start a new episode in every env; return the observations (n, obs_dim)."""
        return self._step(self._seeds, np.ones(self.n, bool), self._no_actions)[0]

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, ...]:
        """Step every env; envs whose episode ended start the next one at once.

        :param actions: (n, action_dim), within the action box
        :return: obs (the reset one where an episode ended), reward, terminated, truncated,
            and the final observation (the step's own observation everywhere)
        """
        actions = np.asarray(actions, np.float64).reshape(self.n, -1)
        return self._step(self._seeds, np.zeros(self.n, bool), actions)

    def close(self) -> None:
        """End the envs (and their worker processes)."""
        self._step.close()

    def __del__(self) -> None:
        step = getattr(self, "_step", None)
        if step is not None:
            step.close()
