"""Meta-World 3.1.1's single-task (MT1) envs, seeded, with ``info["is_success"]``.

The paper ran Meta-World v2; its maintained successor v3 (same 50 tasks) stands in.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from perlin_rl.envs.wrappers import SuccessInfo

MAX_EPISODE_STEPS = 500
"""Meta-World's own episode length (``max_path_length``), which MT1's TimeLimit applies."""


class GoalObservable(gym.Wrapper):
    """Declare the observation space of an MT1 env with its goal visible, as it really is.

    Meta-World 3.1.1 builds its space while the goal is still hidden (goal bounds 0), then makes
    MT1's goal observable without updating the space its wrappers declare; the last three
    entries of the observation (the goal) then fall outside it. They get the task's goal bounds.

    :param env: an MT1 env of ``gymnasium.make("Meta-World/MT1", ...)``.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        space = env.observation_space
        goal = env.unwrapped.goal_space
        low, high = space.low.copy(), space.high.copy()
        low[-3:], high[-3:] = goal.low, goal.high
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float64)


def make_metaworld_env(task: str, seed: int) -> gym.Env:
    """One MT1 env of a task: its 50 goal variations, one drawn per episode from its seed.

    The episode runs its 500 steps whether or not it succeeds (Meta-World's default); the
    success flag ``info["success"]`` is also ``info["is_success"]``.

    :param task: a v3 task name, e.g. ``"reach-v3"``.
    :param seed: seeds the task variations, the env and its action space.
    :raises ImportError: metaworld missing, naming the ``pip install``.
    """
    try:
        import metaworld
    except ImportError as err:
        raise ImportError(
            "suite 'metaworld' needs metaworld: pip install metaworld==3.1.1"
        ) from err
    if task not in metaworld.ALL_V3_ENVIRONMENTS:
        known = ", ".join(sorted(metaworld.ALL_V3_ENVIRONMENTS))
        raise ValueError(f"unknown metaworld task '{task}'; choose one of: {known}")
    # The checker would flag the goal outside the stale space that GoalObservable corrects.
    env = gym.make("Meta-World/MT1", env_name=task, seed=seed, disable_env_checker=True)
    return SuccessInfo(GoalObservable(env))
