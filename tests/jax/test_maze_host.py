"""The MujocoMaze port's Point and Ant tasks in JAX (`jax/envs/maze_host.py`) against gymnasium."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import perlin_rl.envs  # noqa: F401  (registers the gymnasium ids)
from perlin_rl.envs.mujoco_maze.registration import MUJOCO_MAZE_IDS
from perlin_rl.jax.envs import JAX_ENV_IDS, make_jax_env


@pytest.fixture
def x64() -> Any:
    """Float64 for the whole process (the host step runs on XLA's threads)."""
    jax.config.update("jax_enable_x64", True)
    yield
    jax.config.update("jax_enable_x64", False)


def test_every_point_and_ant_task_of_the_port_has_a_jax_version() -> None:
    hosted = {i for i, kw in MUJOCO_MAZE_IDS.items() if kw["agent"] in ("Point", "Ant")}
    swimmers = {i for i, kw in MUJOCO_MAZE_IDS.items() if kw["agent"] == "Swimmer"}
    assert hosted <= set(JAX_ENV_IDS) and len(hosted) > 40
    assert swimmers and not swimmers & set(JAX_ENV_IDS)


def test_a_swimmer_maze_is_refused_by_the_host_step() -> None:
    from perlin_rl.envs.mujoco_maze.batch import MazeEnvBatch

    with pytest.raises(ValueError, match="is a Swimmer maze; choose one of: MujocoMaze/Point"):
        MazeEnvBatch("MujocoMaze/SwimmerUMaze-v0")


def _actions(env_id: str, t: int, rng: np.random.Generator) -> np.ndarray:
    if env_id.startswith("MujocoMaze/Ant"):  # random torques, with stretches of full torque
        torque = rng.uniform(-30, 30, 8) if (t // 40) % 2 else np.full(8, 30.0) * (-1) ** (t // 5)
        return torque.astype(np.float32)
    action = (rng.uniform(-1.2, 1.2, 2) * [1, 0.3]).astype(np.float32)
    return np.array([1.0, 0.02], np.float32) if (t // 40) % 2 == 0 else action


@pytest.mark.parametrize(
    "env_id",
    [
        "MujocoMaze/PointUMaze-v0",
        "MujocoMaze/PointPush-v1",
        "MujocoMaze/PointBilliard-v1",
        "MujocoMaze/AntUMaze-v0",
        "MujocoMaze/AntPush-v1",
    ],
)
def test_whole_episodes_equal_the_gymnasium_env_bit_for_bit(env_id: str, x64: Any) -> None:
    # Point mazes with walls only, with a movable block, and with a free ball, and the Ant on
    # its legs among walls and with a block: contacts on.
    env, params = make_jax_env(env_id)
    env.host_workers = 1
    step, reset = jax.jit(env.step), jax.jit(env.reset)
    reference = gym.make(env_id)
    first, _ = reference.reset(seed=1)
    ref = reference.unwrapped
    obs, state = reset(jax.random.key(0), params)
    state = state.replace(
        qpos=jnp.asarray(ref.data.qpos.copy()), qvel=jnp.asarray(ref.data.qvel.copy())
    )
    np.testing.assert_array_equal(np.asarray(env.get_obs(state)), first)
    assert obs.shape == first.shape
    rng = np.random.default_rng(0)
    for t in range(1000):
        action = _actions(env_id, t, rng)
        want, reward, terminated, truncated, info = reference.step(action)
        _, state, got_reward, got_term, got_trunc, got_info = step(
            jax.random.key(t), state, jnp.asarray(action), params
        )
        np.testing.assert_array_equal(np.asarray(got_info["final_observation"]), want)
        assert float(got_reward) == reward
        assert (bool(got_term), bool(got_trunc)) == (terminated, truncated)
        assert bool(got_info["is_success"]) == info["is_success"]
        if terminated or truncated:
            break
    assert t > 100


@pytest.mark.parametrize("env_id", ["MujocoMaze/PointPush-v1", "MujocoMaze/AntPush-v1"])
def test_the_reset_law_is_mujoco_mazes(env_id: str) -> None:
    env, params = make_jax_env(env_id)
    obs, state = jax.vmap(env.reset, in_axes=(0, None))(
        jax.random.split(jax.random.key(2), 3000), params
    )
    qpos, qvel = np.asarray(state.qpos, np.float64), np.asarray(state.qvel, np.float64)
    # The agent's entries noised (uniform +-0.1, normal sd 0.1: means within 4.5 standard
    # errors), the block's at rest.
    n_q, n_v = env.n_qpos, env.n_qvel
    assert (n_q, n_v) == ((3, 3) if "Point" in env_id else (15, 14))
    init = env.init_qpos[:n_q]
    assert np.abs(qpos[:, :n_q] - init).max() <= 0.1
    assert np.all(np.abs(qpos[:, :n_q].mean(0) - init) < 4.5 * 0.0577 / np.sqrt(3000))
    assert np.all(np.abs(qvel[:, :n_v].std(0) - 0.1) < 4.5 * 0.1 / np.sqrt(6000))
    np.testing.assert_array_equal(qpos[:, n_q:], np.tile(env.init_qpos[n_q:], (3000, 1)))
    assert not qvel[:, n_v:].any() and qpos.shape[1] > n_q
    assert obs.shape == (3000, env.obs_dim)
