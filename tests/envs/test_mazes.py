from collections import deque

import gymnasium as gym
import numpy as np
import pytest

import perlin_rl.envs  # noqa: F401
from perlin_rl.envs.mazes import CORNERS, LAYOUT, START_CELL, maze_map


def _distances(start):
    dist = {start: 0}
    todo = deque([start])
    while todo:
        r, c = todo.popleft()
        for nxt in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if LAYOUT[nxt[0]][nxt[1]] != "#" and nxt not in dist:
                dist[nxt] = dist[(r, c)] + 1
                todo.append(nxt)
    return dist


def test_layout_is_a_maze_of_long_corridors():
    dist = _distances(START_CELL)
    free = {(r, c) for r, line in enumerate(LAYOUT) for c, ch in enumerate(line) if ch != "#"}
    assert set(dist) == free  # every free cell is reachable
    assert [dist[CORNERS[k]] for k in ("top_left", "bottom_right", "top_right")] == [10, 12, 16]
    assert (len(LAYOUT) - 2, 1) == START_CELL
    with pytest.raises(ValueError, match="unknown corners"):
        maze_map(("middle",))


def _put_ball(env, xy):
    point = env.unwrapped.point_env
    point.set_state(np.array([*xy]), np.zeros(2))


@pytest.mark.parametrize("env_id", ["PerlinRL/MazeStatic-v0", "PerlinRL/MazeRandomGoal-v0"])
def test_success_when_the_ball_is_on_the_goal(env_id):
    env = gym.make(env_id)
    assert env.spec.max_episode_steps == 1000
    obs, info = env.reset(seed=3)
    start_xy = env.unwrapped.maze.cell_rowcol_to_xy(np.array(START_CELL))
    assert np.all(np.abs(obs["achieved_goal"] - start_xy) <= 0.25 + 1e-9)
    assert info["is_success"] is False
    obs, reward, terminated, _, info = env.step(np.zeros(2))
    assert (reward, terminated, info["is_success"]) == (0.0, False, False)
    _put_ball(env, obs["desired_goal"])
    obs, reward, terminated, _, info = env.step(np.zeros(2))
    assert (reward, terminated, info["is_success"]) == (1.0, True, True)


def _goal_corner(env, goal):
    cell = tuple(int(v) for v in env.unwrapped.maze.cell_xy_to_rowcol(goal))
    return next(k for k, v in CORNERS.items() if v == cell)


def test_random_goal_draws_all_three_corners_static_only_one():
    # Each draw is uniform over 3 corners: P(some corner never in 30 seeds) <= 3 (2/3)^30 < 2e-5.
    rand = gym.make("PerlinRL/MazeRandomGoal-v0")
    static = gym.make("PerlinRL/MazeStatic-v0")
    seen_rand, seen_static = [], set()
    for seed in range(30):
        obs, _ = rand.reset(seed=seed)
        seen_rand.append(_goal_corner(rand, obs["desired_goal"]))
        obs, _ = static.reset(seed=seed)
        seen_static.add(_goal_corner(static, obs["desired_goal"]))
    assert set(seen_rand) == set(CORNERS)
    assert seen_static == {"top_right"}
    # Without a seed the goal keeps changing across episodes of one env.
    goals = {_goal_corner(rand, rand.reset()[0]["desired_goal"]) for _ in range(30)}
    assert goals == set(CORNERS)
