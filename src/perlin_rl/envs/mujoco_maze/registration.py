"""The gymnasium ids of the MujocoMaze port, ``MujocoMaze/<Agent><Task>-v<k>``, and their entry.

Pure data over :mod:`.tasks`: registering imports neither MuJoCo nor the env module.
"""

from __future__ import annotations

from typing import Any

from perlin_rl.envs.mujoco_maze.tasks import AGENTS, DENSE_TASKS, TASKS

MAX_EPISODE_STEPS = 1000
"""Upstream's time limit of every maze id."""

ENTRY_POINT = "perlin_rl.envs.mujoco_maze.env:MujocoMazeEnv"


def upstream_ids() -> dict[str, dict[str, Any]]:
    """Every id upstream 0.2.0 registers for Point, Ant and Swimmer, with its env kwargs."""
    ids = {}
    for task, variants in TASKS.items():
        for version, spec in enumerate(variants):
            for agent in AGENTS:
                if spec.scale_for(agent) is not None:
                    kwargs = {"agent": agent, "task": task, "version": version}
                    ids[f"MujocoMaze/{agent}{task}-v{version}"] = kwargs
    return ids


def dense_ids() -> dict[str, dict[str, Any]]:
    """Our real dense variants ``MujocoMaze/<Agent><Task>Dense-v0`` (not upstream ids)."""
    ids = {}
    for task in DENSE_TASKS:
        spec = TASKS[task][1]
        for agent in AGENTS:
            if spec.scale_for(agent) is not None:
                kwargs = {"agent": agent, "task": task, "dense": True}
                ids[f"MujocoMaze/{agent}{task}Dense-v0"] = kwargs
    return ids


MUJOCO_MAZE_IDS: dict[str, dict[str, Any]] = {**upstream_ids(), **dense_ids()}
"""Every id of the port with its ``MujocoMazeEnv`` kwargs."""


def register_mujoco_maze() -> None:
    """Register :data:`MUJOCO_MAZE_IDS` with gymnasium (again is a no-op)."""
    import gymnasium as gym

    for env_id, kwargs in MUJOCO_MAZE_IDS.items():
        if env_id not in gym.registry:
            gym.register(
                env_id, entry_point=ENTRY_POINT, kwargs=kwargs, max_episode_steps=MAX_EPISODE_STEPS
            )
