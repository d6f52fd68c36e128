"""The custom mazes v0 (section 4.2, figure 7) on gymnasium-robotics' force-driven PointMaze.

A MuJoCo ball pushed by forces in a maze of long corridors and dead ends, a sparse reward only
at the goal. The v1 mazes, on the MujocoMaze Point agent, are in :mod:`.mujoco_maze.corners`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from perlin_rl.silencers import import_notices_dropped

with import_notices_dropped():
    from gymnasium_robotics.envs.maze.maps import GOAL, RESET
    from gymnasium_robotics.envs.maze.point_maze import PointMazeEnv

from perlin_rl.envs.maze_layout import CORNERS, LAYOUT, START_CELL, check_corners

__all__ = ["CORNERS", "LAYOUT", "START_CELL", "CornerMazeEnv", "maze_map"]


def maze_map(goals: tuple[str, ...]) -> list[list[int | str]]:
    """PointMaze's ``maze_map`` of :data:`LAYOUT` with goals at the named corners only.

    :param goals: names of :data:`CORNERS`; the other corners are free cells.
    """
    check_corners(goals)
    goal_cells = {CORNERS[g] for g in goals}
    cell = {"#": 1, ".": 0, "S": RESET, "G": 0}
    rows = [[cell[c] for c in line] for line in LAYOUT]
    for r, c in goal_cells:
        rows[r][c] = GOAL
    return rows


class CornerMazeEnv(PointMazeEnv):
    """A ball in :data:`LAYOUT` that must reach a goal corner from the bottom-left start.

    **Agent.** gymnasium-robotics' PointMaze ball (MuJoCo, timestep 0.01 s, no gravity). Action:
    the force on x and y in ``[-1, 1]^2`` (an acceleration for the jerk); the speed is clipped
    at 5 cells per second.

    **Observation.** A Dict of ``observation`` (x, y, vx, vy), ``achieved_goal`` (x, y) and
    ``desired_goal`` (the goal's x, y), so the goal is visible; ``make_env`` flattens it.

    **Goals.** Start in the bottom-left cell, goal at the top-right corner (``MazeStatic``) or,
    with ``random_goal=True`` (``MazeRandomGoal``), drawn uniformly each episode from the three
    other corners; both positions jitter by up to a quarter cell, as in PointMaze.

    **Reward, termination.** Sparse: 1 on the step the ball comes within 0.45 cells of the goal,
    which ends the episode (``info["is_success"]`` True), 0 otherwise; truncated after
    :data:`MAZE_MAX_EPISODE_STEPS` steps.

    **Hardness, measured.** Random actions from the start, 1000-step episodes, 30 episodes each:
    i.i.d. Gaussian actions (clipped to [-1, 1]) reached no goal; low-pass filtered Gaussian
    actions (AR(1), coefficient 0.97) reached one in 3 of 30. PPO with white noise (plain SB3
    PPO) at the base preset never learned it: MazeStatic, seeds 0-2 at 300k steps and seed 3 at
    1M, hit the goal in 1 of 1900 training episodes; MazeRandomGoal, seeds 0-2 at 200k steps, in
    7 of 602, all early; every final policy 0/20 in evaluation (``docs/envs.md``).

    :param random_goal: draw the goal from the three other corners each episode.
    :param render_mode: PointMaze's render mode.
    """

    def __init__(self, random_goal: bool = False, render_mode: str | None = None) -> None:
        goals = tuple(CORNERS) if random_goal else ("top_right",)
        super().__init__(
            maze_map=maze_map(goals),
            render_mode=render_mode,
            reward_type="sparse",
            continuing_task=False,
            reset_target=False,
        )
        self.random_goal = random_goal
        self.actions_are = "acceleration"
        # PointMaze's EzPickle records its own arguments; record ours so a copy rebuilds this.
        EzPickle.__init__(self, random_goal, render_mode)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start bottom-left with a new goal (see the class docstring)."""
        obs, info = super().reset(seed=seed, options=options)
        info["is_success"] = info["success"]
        return obs, info

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Apply the force for one step; reward 1 and the end of the episode at the goal."""
        obs, reward, terminated, truncated, info = super().step(action)
        info["is_success"] = info["success"]
        return obs, float(reward), terminated, truncated, info
