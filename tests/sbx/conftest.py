"""Fixtures of the sbx tests: Pendulum envs with short episodes and an action recorder.

No __init__.py here: a package named tests/sbx would hide sbx itself."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecEnvWrapper


def make_pendulum_vec(limits: Iterable[int], seed: int = 0) -> DummyVecEnv:
    """A DummyVecEnv of Pendulum-v1 copies, env i truncated after limits[i] steps."""
    venv = DummyVecEnv(
        [lambda limit=limit: gym.make("Pendulum-v1", max_episode_steps=limit) for limit in limits]
    )
    venv.seed(seed)
    return venv


class ActionRecorder(VecEnvWrapper):
    """Records, at each step, the actions sent, ``probe(obs)`` and the dones.

    ``probe`` runs when the action is sent, so it sees the parameters that chose the action.
    """

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self.obs: Any = None
        self.probe: Callable[[np.ndarray], Any] = lambda obs: obs
        self.steps: list[tuple[Any, np.ndarray]] = []
        self.dones: list[np.ndarray] = []

    def reset(self) -> Any:
        self.obs = self.venv.reset()
        return self.obs

    def step_async(self, actions: np.ndarray) -> None:
        self.steps.append((self.probe(self.obs), np.array(actions, copy=True)))
        self.venv.step_async(actions)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        self.obs = obs
        self.dones.append(dones.copy())
        return obs, rewards, dones, infos


# Pendulum's actions are in [-2, 2]; env 0 ends its episodes every 7 steps, env 1 every 11.
LIMITS = (7, 11)


@pytest.fixture
def pendulum_vec() -> DummyVecEnv:
    """Two Pendulum-v1 envs whose episodes end after LIMITS steps."""
    return make_pendulum_vec(LIMITS)


@pytest.fixture
def recorder(pendulum_vec: DummyVecEnv) -> ActionRecorder:
    """An ActionRecorder around ``pendulum_vec``."""
    return ActionRecorder(pendulum_vec)
