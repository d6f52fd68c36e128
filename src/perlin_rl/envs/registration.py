"""The gymnasium ids this package registers, and their registration.

Entry points are strings, so registering imports neither MuJoCo nor gymnasium-robotics.
"""

from __future__ import annotations

import gymnasium as gym

MAZE_MAX_EPISODE_STEPS = 1000
"""The mazes' time limit: the ball needs about 20 steps per cell at its top speed of 5 cells per
second, so the 16-cell path to the far corner takes some 400 steps of a good policy."""

BOX_MAX_EPISODE_STEPS = 1000
"""The exploration box's time limit, figure 1's trajectory length."""

REGISTERED_IDS = (
    "PerlinRL/ExplorationBox-v0",
    "PerlinRL/MazeStatic-v0",
    "PerlinRL/MazeRandomGoal-v0",
)
"""The gymnasium ids this package registers."""

_ENTRIES = (
    ("perlin_rl.envs.exploration_box:ExplorationBox", {}, BOX_MAX_EPISODE_STEPS),
    ("perlin_rl.envs.mazes:CornerMazeEnv", {"random_goal": False}, MAZE_MAX_EPISODE_STEPS),
    ("perlin_rl.envs.mazes:CornerMazeEnv", {"random_goal": True}, MAZE_MAX_EPISODE_STEPS),
)


def register_envs() -> None:
    """Register :data:`REGISTERED_IDS` with gymnasium (once; again is a no-op)."""
    for env_id, (entry, kwargs, steps) in zip(REGISTERED_IDS, _ENTRIES, strict=True):
        if env_id not in gym.registry:
            gym.register(env_id, entry_point=entry, kwargs=kwargs, max_episode_steps=steps)
