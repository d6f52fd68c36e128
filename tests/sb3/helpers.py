"""Helpers of the SB3 integration tests: tiny envs, a recording noise, a capturing logger."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.logger import KVWriter
from stable_baselines3.common.vec_env import DummyVecEnv

from perlin_rl.noise.white import WhiteNoise


def pendulum_vec(limits: Iterable[int], seed: int | None = 0) -> DummyVecEnv:
    """A DummyVecEnv of Pendulum-v1 copies, env i truncated after limits[i] steps."""
    venv = DummyVecEnv(
        [lambda limit=limit: gym.make("Pendulum-v1", max_episode_steps=limit) for limit in limits]
    )
    if seed is not None:
        venv.seed(seed)
    return venv


class SpyNoise(WhiteNoise):
    """White noise that records every sample and every reset (with the samples drawn so far)."""

    def __init__(self, shape: tuple[int, ...], seed: int | None = None) -> None:
        super().__init__(shape, seed)
        self.samples: list[np.ndarray] = []
        self.resets: list[tuple[int, list[int] | None]] = []

    def sample(self) -> np.ndarray:
        value = super().sample()
        self.samples.append(value.copy())
        return value

    def reset(self, indices: Iterable[int] | None = None) -> None:
        super().reset(indices)
        named = None if indices is None else sorted(int(i) for i in indices)
        self.resets.append((len(self.samples), named))


class CaptureWriter(KVWriter):
    """Keeps every dump of the SB3 logger as a dict."""

    def __init__(self) -> None:
        self.dumps: list[dict[str, Any]] = []

    def write(self, key_values: dict[str, Any], key_excluded: dict, step: int = 0) -> None:
        self.dumps.append(dict(key_values))

    def values(self, key: str) -> list[float]:
        return [float(d[key]) for d in self.dumps if key in d]
