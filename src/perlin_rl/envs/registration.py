"""The gymnasium ids this package registers, and their registration.

Entry points are strings, so registering imports neither MuJoCo nor gymnasium-robotics.
"""

from __future__ import annotations

import gymnasium as gym

from perlin_rl.envs.mujoco_maze.registration import MUJOCO_MAZE_IDS, register_mujoco_maze

MAZE_MAX_EPISODE_STEPS = 1000
"""The mazes' time limit. v0: the ball needs about 20 steps per cell at its top speed of 5 cells
per second, so the 16-cell path to the far corner takes some 400 steps of a good policy. v1:
the Point crosses a cell of 4 in 4 full steps, so that path takes some 70 steps."""

BOX_MAX_EPISODE_STEPS = 1000
"""The exploration box's time limit, figure 1's trajectory length."""

REGISTERED_IDS = (
    "PerlinRL/ExplorationBox-v0",
    "PerlinRL/MazeStatic-v0",
    "PerlinRL/MazeRandomGoal-v0",
    "PerlinRL/MazeStatic-v1",
    "PerlinRL/MazeRandomGoal-v1",
    *MUJOCO_MAZE_IDS,
)
"""The gymnasium ids this package registers (the MujocoMaze port's: ``MUJOCO_MAZE_IDS``)."""

_CORNERS_V1 = "perlin_rl.envs.mujoco_maze.corners:CornerMazeV1"
_ENTRIES = (
    ("perlin_rl.envs.exploration_box:ExplorationBox", {}, BOX_MAX_EPISODE_STEPS),
    ("perlin_rl.envs.mazes:CornerMazeEnv", {"random_goal": False}, MAZE_MAX_EPISODE_STEPS),
    ("perlin_rl.envs.mazes:CornerMazeEnv", {"random_goal": True}, MAZE_MAX_EPISODE_STEPS),
    (_CORNERS_V1, {"random_goal": False}, MAZE_MAX_EPISODE_STEPS),
    (_CORNERS_V1, {"random_goal": True}, MAZE_MAX_EPISODE_STEPS),
)


def register_envs() -> None:
    """Register :data:`REGISTERED_IDS` with gymnasium (once; again is a no-op)."""
    for env_id, (entry, kwargs, steps) in zip(REGISTERED_IDS, _ENTRIES, strict=False):
        if env_id not in gym.registry:
            gym.register(env_id, entry_point=entry, kwargs=kwargs, max_episode_steps=steps)
    register_mujoco_maze()
