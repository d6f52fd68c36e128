"""The custom mazes v1 (``PerlinRL/MazeStatic-v1``, ``PerlinRL/MazeRandomGoal-v1``) on the port.

The layout of section 4.2 (:mod:`perlin_rl.envs.maze_layout`) built by the MujocoMaze builder
with its kinematic Point agent and MujocoMaze's sparse goal reward.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from perlin_rl.envs.maze_layout import CORNERS, LAYOUT, START_CELL, check_corners
from perlin_rl.envs.mujoco_maze.env import MujocoMazeEnv
from perlin_rl.envs.mujoco_maze.structure import parse
from perlin_rl.envs.mujoco_maze.tasks import Goal, TaskSpec

CELL_SIZE = 4.0
"""The cell size: MujocoMaze's Point scaling (a full forward step is a quarter cell)."""

_CELL = {"#": "B", ".": ".", "S": "R", "G": "."}


def corner_task(corner: str) -> TaskSpec:
    """Return the :data:`LAYOUT` maze with its goal at one corner, as a MujocoMaze task.

    The layout's rows are flipped so that its top row is north (+y) in the world.

    :param corner: one of :data:`CORNERS`.
    """
    check_corners((corner,))
    structure = parse(["".join(_CELL[c] for c in row) for row in reversed(LAYOUT)])
    (gr, gc), (sr, sc) = CORNERS[corner], START_CELL
    goal = Goal((float(gc - sc), float(sr - gr)))  # in cells from the start; rows grow south
    return TaskSpec(f"Corner_{corner}", structure, scaling=(None, CELL_SIZE, None), goals=(goal,))


class CornerMazeV1(MujocoMazeEnv):
    """The Point agent of MujocoMaze in the custom maze; reach a corner from the bottom-left.

    **Agent, action, physics.** MujocoMaze's Point (:class:`.env.MujocoMazeEnv`): action
    ``(forward, turn)`` in ``[-1, 1] x [-0.25, 0.25]``, position and heading increments
    (``actions_are == "velocity"``), manual wall collision with restitution 0.8; cells of 4.

    **Observation.** MujocoMaze's Point observation ``[x, y, heading, vx, vy, vheading,
    0.001 t]``; with ``observe_goal`` the goal's ``(x, y)`` is appended (without it a random
    goal is invisible to the policy; the paper does not say, hence the option).

    **Goals.** Start in the bottom-left cell with MujocoMaze's reset noise; goal at the
    top-right corner's centre, or with ``random_goal`` one of the three other corners drawn
    uniformly each episode from the env's seeded generator.

    **Reward, termination.** MujocoMaze's sparse goal reward: 1 within 0.6 of the goal's centre,
    which ends the episode (``info["is_success"]``), else -0.0001 per step; the registry
    truncates at 1000 steps.

    :param random_goal: draw the goal corner each episode.
    :param observe_goal: append the goal's position to the observation; None: only with
        ``random_goal``.
    :param contacts: MuJoCo's contacts on (as upstream); False: off, the jax engine's physics
        (:class:`.env.MujocoMazeEnv`).
    :param observe_velocity: the Point's velocities ``(vx, vy, vheading)`` in the observation,
        as upstream; False writes zeros there (same shape), so that the policy cannot sense the
        walls' contact kicks through them.
    :param render_mode: None or ``"rgb_array"``.
    """

    def __init__(
        self,
        random_goal: bool = False,
        observe_goal: bool | None = None,
        contacts: bool = True,
        observe_velocity: bool = True,
        render_mode: str | None = None,
    ) -> None:
        self.random_goal = random_goal
        self.observe_velocity = observe_velocity
        self.observe_goal = random_goal if observe_goal is None else observe_goal
        names = tuple(CORNERS) if random_goal else ("top_right",)
        self.corner_tasks = {name: corner_task(name) for name in names}
        self.corner = "top_right"
        super().__init__(
            "Point", corner_task("top_right"), contacts=contacts, render_mode=render_mode
        )
        self.actions_are = "velocity"

    def _obs(self) -> np.ndarray:
        obs = super()._obs()
        if not self.observe_velocity:
            obs[3:6] = 0.0
        if self.observe_goal:
            return np.concatenate([obs, self.goals[0][:2]])
        return obs

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start bottom-left; with ``random_goal`` draw the goal corner (see the class)."""
        obs, info = super().reset(seed=seed, options=options)
        if self.random_goal:
            names = list(self.corner_tasks)
            self.corner = names[int(self.np_random.integers(len(names)))]
            self.task = self.corner_tasks[self.corner]
            self.goals = self.task.goal_positions(self.scale)
            self.model.site_pos[0, :2] = self.goals[0][:2]
            obs = self._obs()
        info["goal"] = self.corner
        return obs, info
