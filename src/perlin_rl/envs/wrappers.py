"""Small gymnasium wrappers the suites share.

Each bridges one difference between a suite's env and what SB3 and our harness expect.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym


class SuccessInfo(gym.Wrapper):
    """Expose a suite's own success flag as ``info["is_success"]`` (a bool), SB3's key.

    :param env: an env whose info carries ``key`` (PointMaze, AntMaze, Meta-World: ``"success"``).
    :param key: the env's own key of its success flag.
    """

    def __init__(self, env: gym.Env, key: str = "success") -> None:
        super().__init__(env)
        self.key = key

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        """Reset the env and add ``is_success``."""
        obs, info = self.env.reset(**kwargs)
        info["is_success"] = bool(info.get(self.key, False))
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Step the env and add ``is_success``."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["is_success"] = bool(info.get(self.key, False))
        return obs, reward, terminated, truncated, info
