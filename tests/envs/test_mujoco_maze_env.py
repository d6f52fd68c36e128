"""The MujocoMaze port: every id builds, seeding, bad input, upstream's quirks, custom mazes v1."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import perlin_rl.envs  # noqa: F401  registers the ids
from perlin_rl.envs.mujoco_maze import MUJOCO_MAZE_IDS
from perlin_rl.envs.mujoco_maze.collision import WallCollider, wall_segments
from perlin_rl.envs.mujoco_maze.corners import CornerMazeV1
from perlin_rl.envs.mujoco_maze.env import MujocoMazeEnv
from perlin_rl.envs.mujoco_maze.structure import parse, xy_limits
from perlin_rl.envs.mujoco_maze.tasks import TASKS
from perlin_rl.experiments.config.parsing import build_sweep_config


@pytest.mark.parametrize("env_id", list(MUJOCO_MAZE_IDS))
def test_every_id_builds_resets_and_steps(env_id, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo logs SwimmerPush's instability to ./MUJOCO_LOG.TXT
    env = gym.make(env_id)
    assert env.spec.max_episode_steps == 1000
    obs, info = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape and not info["is_success"]
    for _ in range(3):
        obs, reward, _, truncated, info = env.step(env.action_space.sample())
    assert obs.shape == env.observation_space.shape and np.isfinite(reward)
    assert isinstance(info["is_success"], bool) and not truncated


def test_ids_cover_upstream_registry():
    point = [i for i, kw in MUJOCO_MAZE_IDS.items() if kw["agent"] == "Point" and "dense" not in kw]
    ant = [i for i, kw in MUJOCO_MAZE_IDS.items() if kw["agent"] == "Ant" and "dense" not in kw]
    assert (len(point), len(ant)) == (30, 25)
    assert "MujocoMaze/PointBilliard-v4" in point and "MujocoMaze/AntBilliard-v0" not in ant
    assert "MujocoMaze/SwimmerBlockMaze-v0" not in MUJOCO_MAZE_IDS
    assert "MujocoMaze/PointUMazeDense-v0" in MUJOCO_MAZE_IDS


def test_same_seed_same_episode_other_seed_other_start():
    a, b = MujocoMazeEnv("Point", "UMaze"), MujocoMazeEnv("Point", "UMaze")
    oa, ob = a.reset(seed=4)[0], b.reset(seed=4)[0]
    np.testing.assert_array_equal(oa, ob)
    actions = np.random.default_rng(0).uniform(-1, 1, (50, 2))
    for act in actions:
        np.testing.assert_array_equal(a.step(act)[0], b.step(act)[0])
    assert not np.array_equal(a.reset(seed=5)[0], b.reset(seed=6)[0])


def test_point_observation_and_kinematics():
    env = MujocoMazeEnv("Point", "4Rooms", 1)
    env.reset(seed=0)
    env.set_state(np.array([0.0, 0.0, 3.1]), np.zeros(3))
    obs, reward, terminated, _, _ = env.step(np.array([0.5, 0.2]))
    heading = 3.1 + 0.2 - 2 * np.pi  # wrapped once
    assert obs[2] == pytest.approx(heading)
    np.testing.assert_allclose(obs[:2], 0.5 * np.array([np.cos(heading), np.sin(heading)]))
    assert obs[-1] == pytest.approx(0.001) and reward == pytest.approx(-0.0001)
    assert obs.shape == (7,) and not terminated


def test_out_of_box_actions_are_clipped():
    a, b = MujocoMazeEnv("Point", "UMaze"), MujocoMazeEnv("Point", "UMaze")
    a.reset(seed=1)
    b.reset(seed=1)
    np.testing.assert_array_equal(a.step(np.array([5.0, -3.0]))[0], b.step([1.0, -0.25])[0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"agent": "Reacher"}, r"unknown maze agent 'Reacher'; choose one of: Point, Ant, Swimmer"),
        ({"task": "Maze9"}, r"unknown maze task 'Maze9'; choose one of: SimpleRoom.*Billiard"),
        ({"task": "UMaze", "version": 2}, r"unknown reward version 2 of 'UMaze'; choose one of: 0"),
        ({"task": "UMaze", "version": "1"}, r"unknown reward version '1' of 'UMaze'"),
        ({"agent": "Ant", "task": "Billiard", "version": 1}, r"no Ant in task .*: Point"),
        ({"render_mode": "human"}, r"unknown render_mode 'human'; choose one of: rgb_array"),
        ({"task": "Billiard", "dense": True}, r"no dense variant of task 'Billiard'"),
    ],
)
def test_bad_construction_names_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MujocoMazeEnv(**kwargs)


def test_bad_actions_name_the_value():
    env = MujocoMazeEnv("Point", "UMaze")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action of shape \(3,\).*shape \(2,\)"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"action \[nan, 0.0\] is not finite"):
        env.step(np.array([np.nan, 0.0]))


def _at(env, xy, heading=0.0):
    env.reset(seed=0)
    qpos = env.data.qpos.copy()
    qpos[:2], qpos[2] = xy, heading
    env.set_state(qpos, np.zeros_like(env.data.qvel))


def test_dist_reward_ids_are_sparse_as_upstream_and_dense_is_real():
    v0, v1 = MujocoMazeEnv("Point", "UMaze", 0), MujocoMazeEnv("Point", "UMaze", 1)
    dense = MujocoMazeEnv("Point", "UMaze", dense=True)
    for env in (v0, v1, dense):
        _at(env, (4.0, 0.0))
    r0, r1, rd = (e.step(np.zeros(2))[1] for e in (v0, v1, dense))
    assert r0 == r1 == pytest.approx(-0.0001)
    assert rd == pytest.approx(-np.hypot(4.0, 8.0) / 4.0, rel=1e-3)
    for env in (v0, dense):
        _at(env, (0.0, 7.6))
        _, _, terminated, _, info = env.step(np.zeros(2))
        assert terminated and info["is_success"]
    assert v0.step(np.zeros(2))[1] == 1.0


def test_subgoal_ends_the_episode_without_success():
    env = MujocoMazeEnv("Point", "4Rooms", 2)
    _at(env, (0.0, -24.0))  # the first subgoal, (0, -6) cells
    _, reward, terminated, _, info = env.step(np.zeros(2))
    assert terminated and reward == 0.5 and not info["is_success"]


def test_point_fall_never_terminates_its_goal_has_a_height():
    env = MujocoMazeEnv("Point", "Fall", 1)
    _at(env, env.goals[0][:2])
    _, _, terminated, _, _ = env.step(np.zeros(2))
    assert not terminated  # upstream compares the goal's z = 4.5 with the Point's heading


def test_no_reward_square_room_is_simple_room_as_upstream():
    assert TASKS["SquareRoom"][2].structure == TASKS["SimpleRoom"][1].structure
    assert TASKS["Corridor"][2].goals == ()


def test_walls_hold_the_point():
    env = MujocoMazeEnv("Point", "UMaze", 1)
    env.reset(seed=0)
    xmin, xmax, ymin, ymax = xy_limits(env.task.structure, env.scale)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        act = np.array([1.0, rng.uniform(-0.25, 0.25)])
        obs, *_ = env.step(act)
        assert xmin + 0.3 < obs[0] < xmax - 0.3 and ymin + 0.3 < obs[1] < ymax - 0.3
        assert not (obs[1] > 2.0 and obs[1] < 6.0 and obs[0] < 6.0)  # the U's middle wall


def test_collision_bounces_with_restitution():
    structure = parse(["BBB", "BRB", "BBB"])
    collider = WallCollider(wall_segments(structure, 4.0, 0.4))
    assert collider.segments.shape == (4, 2, 2)
    # The east wall's face is at x = 2 - 0.4 = 1.6; a move to 2.6 crosses it by 1.0.
    end = collider.resolve(np.array([1.0, 0.0]), np.array([2.6, 0.0]), 0.8)
    np.testing.assert_allclose(end, [1.6 - 0.8, 0.0])
    assert collider.resolve(np.array([0.0, 0.0]), np.array([0.5, 0.5]), 0.8) is None


def test_render_is_a_top_down_picture():
    env = gym.make("MujocoMaze/PointUMaze-v1", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.shape == (5 * 32, 5 * 32, 3)
    assert len({tuple(p) for p in img.reshape(-1, 3)}) >= 4  # floor, wall, goal, agent


def test_corner_maze_v1_static_and_random_goal():
    static = gym.make("PerlinRL/MazeStatic-v1")
    obs, info = static.reset(seed=0)
    assert obs.shape == (7,) and info["goal"] == "top_right"
    np.testing.assert_allclose(static.unwrapped.goals[0], [24.0, 24.0])
    assert static.unwrapped.actions_are == "velocity"
    random = gym.make("PerlinRL/MazeRandomGoal-v1")
    corners = {random.reset(seed=s)[1]["goal"] for s in range(30)}
    assert corners == {"top_left", "top_right", "bottom_right"}
    obs, info = random.reset(seed=3)
    np.testing.assert_allclose(obs[-2:], random.unwrapped.goals[0][:2])
    assert random.reset(seed=3)[1]["goal"] == info["goal"]


def test_contacts_off_leaves_the_manual_collision_alone():
    # Upstream's Point touches the floor (and the walls); with contacts off MuJoCo finds none,
    # while the manual collision still holds the point in the maze.
    on, off = CornerMazeV1(), CornerMazeV1(contacts=False)
    seen = {True: 0, False: 0}
    for env in (on, off):
        env.reset(seed=0)
        for _ in range(200):
            env.step(np.array([1.0, 0.05]))
            seen[env.contacts] += env.data.ncon
        x, y = env.data.qpos[:2]
        xmin, xmax, ymin, ymax = xy_limits(env.task.structure, env.scale)
        assert xmin < x < xmax and ymin < y < ymax
    assert seen[True] > 0 and seen[False] == 0


def test_unobserved_velocities_are_zeros_and_change_nothing_else():
    seen, blind = CornerMazeV1(), CornerMazeV1(observe_velocity=False)
    a, _ = seen.reset(seed=1)
    b, _ = blind.reset(seed=1)
    for _ in range(50):
        np.testing.assert_array_equal(b[3:6], 0.0)
        np.testing.assert_array_equal(np.delete(a, [3, 4, 5]), np.delete(b, [3, 4, 5]))
        a, *_ = seen.step(np.array([1.0, 0.1]))
        b, *_ = blind.step(np.array([1.0, 0.1]))
    assert np.abs(a[3:6]).max() > 0.0


def test_corner_maze_v1_goal_reached():
    env = CornerMazeV1()
    _at(env, (23.7, 24.0))
    _, reward, terminated, _, info = env.step(np.zeros(2))
    assert terminated and info["is_success"] and reward == 1.0


@pytest.mark.parametrize("name", ["maze_v1_static", "maze_v1_random_goal", "mujocomaze_point"])
def test_sweep_configs_on_the_port_validate(name):
    config = build_sweep_config(Path(__file__).parents[2] / "experiments" / f"{name}.yaml")
    assert config.timesteps == 1_000_000 and len(config.noises) >= 5
    assert all(env.startswith(("mazes/", "mujocomaze/")) for env in config.envs)
