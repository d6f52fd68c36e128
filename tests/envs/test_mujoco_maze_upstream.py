"""Cross-check against upstream mujoco-maze 0.2.0: same start, same actions, same numbers."""

from __future__ import annotations

import numpy as np
import pytest
import upstream_maze  # tests/envs/upstream_maze.py, on the path by pytest's rootdir insertion

from perlin_rl.envs.mujoco_maze.env import MujocoMazeEnv

POINT_IDS = upstream_maze.upstream_ids("Point")


def _actions(env: MujocoMazeEnv, n: int, seed: int) -> np.ndarray:
    """In-box actions, mostly full speed ahead so the walls get hit, some at the box's edges."""
    rng = np.random.default_rng(seed)
    low, high = env.action_space.low, env.action_space.high
    actions = rng.uniform(low, high, size=(n, low.shape[0]))
    if env.agent.name == "Point":
        ahead = rng.random(n) < 0.6
        actions[ahead, 0] = 1.0
        edge = rng.random(n) < 0.1
        actions[edge] = np.where(rng.random((edge.sum(), 2)) < 0.5, low, high)
    return actions


def _run_both(ours: MujocoMazeEnv, theirs: object, actions: np.ndarray) -> int:
    """Step both from our reset state; assert equal observations, rewards, terminations."""
    theirs.wrapped_env.set_state(ours.data.qpos.copy(), ours.data.qvel.copy())
    theirs.t = 0
    for k, a in enumerate(actions):
        obs, reward, terminated, _, info = ours.step(a)
        obs_u, reward_u, done_u, info_u = theirs.step(a.copy())
        np.testing.assert_allclose(obs, obs_u, rtol=1e-9, atol=1e-9, err_msg=f"step {k}")
        assert reward == pytest.approx(reward_u, rel=1e-9, abs=1e-12), f"step {k}"
        assert terminated == bool(done_u), f"step {k}"
        np.testing.assert_allclose(info["position"], info_u["position"], atol=1e-9)
        if terminated:
            return k + 1
    return len(actions)


@pytest.mark.parametrize(
    ("k", "task", "version"),
    [(k, t, v) for k, (t, v) in enumerate(POINT_IDS)],
    ids=[f"{t}-v{v}" for t, v in POINT_IDS],
)
def test_point_matches_upstream_on_every_task(k: int, task: str, version: int) -> None:
    ours = MujocoMazeEnv("Point", task, version)
    theirs = upstream_maze.upstream_env("Point", task, version)
    ours.reset(seed=k)
    _run_both(ours, theirs, _actions(ours, 150, seed=100 + k))
    assert ours.observation_space.shape == theirs.observation_space.shape
    # Upstream's bounds are float32, ours float64.
    np.testing.assert_allclose(ours.observation_space.high, theirs.observation_space.high, 1e-6)
    np.testing.assert_allclose(ours.observation_space.low, theirs.observation_space.low, 1e-6)


GOAL_IDS = [
    (t, v) for t, v in POINT_IDS if t not in ("Billiard", "Fall") and (t, v) != ("Corridor", 2)
]


@pytest.mark.parametrize(("task", "version"), GOAL_IDS, ids=[f"{t}-v{v}" for t, v in GOAL_IDS])
def test_point_reaches_goal_as_upstream(task: str, version: int) -> None:
    """Started next to each goal, both envs give the same reward and terminate on one step."""
    ours = MujocoMazeEnv("Point", task, version)
    theirs = upstream_maze.upstream_env("Point", task, version)
    for goal in ours.goals:
        ours.reset(seed=0)
        qpos = ours.data.qpos.copy()
        qpos[:2] = goal[:2] - np.array([0.5, 0.0])
        qpos[2] = 0.0
        ours.set_state(qpos, np.zeros_like(ours.data.qvel))
        steps = _run_both(ours, theirs, np.array([[0.3, 0.0], [0.3, 0.0]]))
        assert steps == 1


@pytest.mark.parametrize(
    ("task", "version"), [("UMaze", 0), ("UMaze", 1), ("Push", 1), ("Fall", 1), ("4Rooms", 2)]
)
def test_ant_matches_upstream(task: str, version: int) -> None:
    """UMaze as the issue asks; Push and Fall add a movable block, a chasm and the elevation."""
    ours = MujocoMazeEnv("Ant", task, version)
    theirs = upstream_maze.upstream_env("Ant", task, version)
    ours.reset(seed=3)
    _run_both(ours, theirs, _actions(ours, 100, seed=7))


def test_swimmer_umaze_matches_upstream() -> None:
    ours = MujocoMazeEnv("Swimmer", "UMaze", 1)
    theirs = upstream_maze.upstream_env("Swimmer", "UMaze", 1)
    ours.reset(seed=1)
    _run_both(ours, theirs, _actions(ours, 60, seed=2))
