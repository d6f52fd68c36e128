"""The batched Point step (`envs/mujoco_maze/batch.py`) against the one-env gymnasium code."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import perlin_rl.envs  # noqa: F401  (registers the gymnasium ids)
from perlin_rl.envs.host_workers import HostWorkers
from perlin_rl.envs.mujoco_maze.batch import MjStates, PointBatch, point_model
from perlin_rl.envs.mujoco_maze.point import point_kinematics, point_kinematics_many


def test_batched_kinematics_equal_the_one_env_step_bit_for_bit() -> None:
    rng = np.random.default_rng(0)
    n = 5000
    qpos = rng.uniform(-10, 10, (n, 3)) * [1, 1, 0.35]
    qpos[:100, 2] = np.pi - 1e-3  # turns that wrap past pi and -pi
    qpos[100:200, 2] = -np.pi + 1e-3
    qvel = rng.normal(0, 8, (n, 3))
    action = rng.uniform(-1, 1, (n, 2)) * [1, 0.25]
    action[:200, 1] = np.sign(qpos[:200, 2]) * 0.25
    got_qpos, got_qvel = point_kinematics_many(qpos, qvel, action)
    for i in range(n):
        want_qpos, want_qvel = point_kinematics(qpos[i], qvel[i], action[i])
        np.testing.assert_array_equal(got_qpos[i], want_qpos)
        np.testing.assert_array_equal(got_qvel[i], want_qvel)
    assert np.abs(got_qpos[:200, 2]).max() <= np.pi


def test_batched_collision_equals_the_one_env_collider_bit_for_bit() -> None:
    collider = PointBatch().collider
    rng = np.random.default_rng(1)
    n = 20_000
    old = rng.uniform(-4, 28, (n, 2))
    new = old + rng.normal(0, 1.5, (n, 2))
    new[:100] = old[:100]  # moves too short to collide
    near = collider.may_cross(old, new)
    end, hit = collider.resolve_many(old, new, 0.8)
    for i in range(n):
        want = collider.resolve(old[i], new[i].copy(), 0.8)
        assert (want is not None) == bool(hit[i])
        np.testing.assert_array_equal(end[i], new[i] if want is None else want)
        assert near[i] or want is None
    # Enough of each case: bounces, bounces that would cross a wall again (the agent stays),
    # and moves that touch no wall.
    stays = hit & np.all(end == old, axis=1)
    assert hit.sum() > 3000 and stays.sum() > 10 and (~near).sum() > 3000


def test_one_batch_of_random_states_equals_one_gymnasium_env_each() -> None:
    # Each env of a batch steps as its own gymnasium env from the same state.
    env = gym.make("PerlinRL/MazeStatic-v1")
    ref = env.unwrapped
    batch = PointBatch()
    rng = np.random.default_rng(2)
    n = 16
    qpos = np.column_stack([rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)])
    qvel = rng.normal(0, 3, (n, 3))
    warm = np.zeros((n, 3))
    settle = np.ones(n, bool)
    action = (rng.uniform(-1, 1, (n, 2)) * [1, 0.25]).astype(np.float32).astype(np.float64)
    got = batch(qpos, qvel, warm, settle, action)
    for i in range(n):
        env.reset(seed=0)
        mujoco.mj_resetData(ref.model, ref.data)  # the zero warm start of a reset
        ref.set_state(qpos[i], qvel[i])  # then mj_forward, as `reset` does
        obs = env.step(action[i].astype(np.float32))[0]
        np.testing.assert_array_equal(got[0][i], obs[:3])
        np.testing.assert_array_equal(got[1][i], obs[3:6])
        np.testing.assert_array_equal(got[2][i], ref.data.qacc_warmstart)


def test_worker_processes_give_the_in_process_numbers() -> None:
    rng = np.random.default_rng(3)
    n = 9
    args = (
        rng.uniform(-1, 1, (n, 3)),
        rng.normal(0, 1, (n, 3)),
        np.zeros((n, 3)),
        np.ones(n, bool),
        rng.uniform(-1, 1, (n, 2)) * [1, 0.25],
    )
    workers = HostWorkers("perlin_rl.envs.mujoco_maze.batch:PointBatch", 2)
    try:
        remote = workers(*args)
        again = workers(*args)
    finally:
        workers.close()
    local = PointBatch()(*args)
    for a, b, c in zip(remote, again, local, strict=True):
        np.testing.assert_array_equal(a, c)
        np.testing.assert_array_equal(b, c)


def state(n: int, nv: int = 3) -> tuple[np.ndarray, ...]:
    """Zero states of `n` envs (qvel of `nv` entries), settled, with zero actions."""
    return np.zeros((n, 3)), np.zeros((n, nv)), np.zeros((n, 3)), np.ones(n, bool), np.zeros((n, 2))


def test_a_failing_worker_call_raises_in_the_caller() -> None:
    workers = HostWorkers("perlin_rl.envs.mujoco_maze.batch:PointBatch", 1)
    try:
        with pytest.raises(TypeError, match="state size should equal mj_stateSize"):
            workers(*state(2, nv=4))
        # The worker serves on after an error.
        out = workers(*state(1))
        assert out[0].shape == (1, 3)
    finally:
        workers.close()


def test_states_with_actuator_dynamics_are_refused() -> None:
    assert MjStates(point_model()).nq == 3
    model = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><joint name='j' type='slide'/><geom size='.1'/></body>"
        "</worldbody><actuator><general joint='j' dyntype='filter'/></actuator></mujoco>"
    )
    with pytest.raises(ValueError, match="1 actuator states"):
        MjStates(model)
    with pytest.raises(ValueError, match="workers must be at least 1, got 0"):
        HostWorkers("perlin_rl.envs.mujoco_maze.batch:PointBatch", 0)
