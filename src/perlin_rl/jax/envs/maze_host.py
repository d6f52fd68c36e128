"""The MujocoMaze port's Point and Ant tasks in JAX: the gymnasium env's own step on the host.

Each env's MuJoCo state (qpos, qvel, warm start) is held as arrays; one callback steps every
env of every lane through `perlin_rl.envs.mujoco_maze.batch.MazeEnvBatch`, which runs the
gymnasium env's `step` on it, so the physics (contacts, blocks, balls), rewards and terminations
are the env's bit for bit. The reset draws MujocoMaze's reset noise in JAX (the same law).
"""

from __future__ import annotations

import functools
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct
from gymnax.environments import environment, spaces

from perlin_rl.envs.host_workers import HostWorkers
from perlin_rl.envs.mujoco_maze.batch import MazeEnvBatch
from perlin_rl.envs.mujoco_maze.env import RESET_NOISE
from perlin_rl.envs.mujoco_maze.registration import MAX_EPISODE_STEPS
from perlin_rl.jax.envs.host_physics import device_share, host_call


@struct.dataclass
class MazeHostState(environment.EnvState):
    """The env's MuJoCo state.

    :ivar qpos: the whole qpos (the agent's entries, then blocks' and balls')
    :ivar qvel: the whole qvel (the same)
    :ivar warm: MuJoCo's warm start `qacc_warmstart`
    :ivar settle: just reset: the host forwards the state first, as the env's `reset` does
    :ivar time: steps taken in the episode
    """

    qpos: jax.Array
    qvel: jax.Array
    warm: jax.Array
    settle: jax.Array
    time: int


@struct.dataclass
class MazeHostParams(environment.EnvParams):
    """The env's parameters.

    :ivar max_steps_in_episode: the registry's time limit
    """

    max_steps_in_episode: int = MAX_EPISODE_STEPS


class MujocoMazeHost(environment.Environment[MazeHostState, MazeHostParams]):
    """A ``MujocoMaze/Point...`` or ``Ant...`` id: the gymnasium env's step on the host.

    :param env_id: the gymnasium id
    :param contacts: MuJoCo's contacts, as the gymnasium env's option
    :param host_workers: processes that run the host step; 1 runs it in this process
    """

    def __init__(self, env_id: str, contacts: bool = True, host_workers: int = 1) -> None:
        super().__init__()
        self.env_id = env_id
        self.contacts = contacts
        probe = MazeEnvBatch(env_id, contacts=contacts)
        env = probe.env
        self.obs_dim = probe.obs_dim
        self.n_qpos, self.n_qvel = int(env.agent.n_qpos), int(env.agent.n_qvel)
        self.init_qpos, self.init_qvel = (np.asarray(x, np.float64) for x in probe.reset_state())
        env.set_state(self.init_qpos, self.init_qvel)
        # At a reset only the agent moves: the observed blocks' and balls' positions are these.
        self.extra = np.concatenate([env.data.xpos[b] for b in env._bodies] or [np.zeros(0)])
        low, high = env.action_space.low, env.action_space.high
        self.low, self.high = np.asarray(low, np.float64), np.asarray(high, np.float64)
        self.obs_low = np.asarray(env.observation_space.low, np.float64)
        self.obs_high = np.asarray(env.observation_space.high, np.float64)
        self.host_workers = host_workers

    @property
    def default_params(self) -> MazeHostParams:
        """The registry's 1000-step limit."""
        return MazeHostParams()

    def step_env(
        self, key: jax.Array, state: MazeHostState, action: jax.Array, params: MazeHostParams
    ) -> tuple[jax.Array, MazeHostState, jax.Array, jax.Array, dict[str, Any]]:
        """One step of the gymnasium env on the host.

        :param key: unused (the step is deterministic)
        :param state: the current state
        :param action: the agent's action; clipped to the box by the env
        :param params: the env's parameters
        """
        dtype = state.qpos.dtype
        shapes = (
            jax.ShapeDtypeStruct(state.qpos.shape, dtype),
            jax.ShapeDtypeStruct(state.qvel.shape, dtype),
            jax.ShapeDtypeStruct(state.warm.shape, dtype),
            jax.ShapeDtypeStruct((self.obs_dim,), dtype),
            jax.ShapeDtypeStruct((), dtype),
            jax.ShapeDtypeStruct((), jnp.bool_),
            jax.ShapeDtypeStruct((), jnp.bool_),
        )
        qpos, qvel, warm, obs, reward, terminated, success = host_call(
            functools.partial(maze_batch, self.env_id, self.contacts, self.host_workers),
            shapes,
            state.qpos,
            state.qvel,
            state.warm,
            state.settle,
            jnp.asarray(state.time, dtype),
            jnp.reshape(action, (-1,)).astype(dtype),
        )
        state = MazeHostState(
            qpos=qpos,
            qvel=qvel,
            warm=warm,
            settle=jnp.zeros_like(state.settle),
            time=state.time + 1,
        )
        return obs, state, reward, terminated, {"is_success": success}

    def reset_env(self, key: jax.Array, params: MazeHostParams) -> tuple[jax.Array, MazeHostState]:
        """MujocoMaze's reset: the agent's qpos + U(-0.1, 0.1), qvel 0.1 N(0, 1), the rest at rest.

        :param key: the PRNG key of this reset
        :param params: the env's parameters
        """
        k_pos, k_vel = jax.random.split(key)
        n_q, n_v = self.n_qpos, self.n_qvel
        init_qpos = jnp.asarray(self.init_qpos, dtype=float)
        qpos = init_qpos.at[:n_q].add(
            jax.random.uniform(k_pos, (n_q,), minval=-RESET_NOISE, maxval=RESET_NOISE)
        )
        noise = jax.random.normal(k_vel, (n_v,)) * RESET_NOISE
        qvel = jnp.zeros(self.init_qvel.shape).at[:n_v].set(noise)
        state = MazeHostState(
            qpos=qpos, qvel=qvel, warm=jnp.zeros_like(qvel), settle=jnp.asarray(True), time=0
        )
        return self.get_obs(state), state

    def get_obs(self, state: MazeHostState, params: Any = None, key: Any = None) -> jax.Array:
        """Return the env's observation at a reset (after a step the host returns the env's own).

        `[the agent's first three qpos, the observed blocks' and balls' positions, its other
        qpos, its qvel, 0.001 t]` (the Point's first three are x, y and heading).
        """
        return jnp.concatenate(
            [
                state.qpos[:3],
                jnp.asarray(self.extra, dtype=state.qpos.dtype),
                state.qpos[3 : self.n_qpos],
                state.qvel[: self.n_qvel],
                jnp.reshape(state.time * 0.001, (1,)).astype(state.qpos.dtype),
            ]
        )

    @property
    def name(self) -> str:
        """The gymnasium id."""
        return self.env_id

    @property
    def num_actions(self) -> int:
        """The action's size (the Point: forward and turn; the Ant: eight torques)."""
        return int(self.low.shape[0])

    def action_space(self, params: MazeHostParams | None = None) -> spaces.Box:
        """Return the agent's action box."""
        return spaces.Box(jnp.asarray(self.low), jnp.asarray(self.high), self.low.shape, float)

    def observation_space(self, params: MazeHostParams | None = None) -> spaces.Box:
        """Return the gymnasium env's observation box."""
        return spaces.Box(
            jnp.asarray(self.obs_low), jnp.asarray(self.obs_high), self.obs_low.shape, float
        )


@functools.cache
def maze_batch(env_id: str, contacts: bool, workers: int, device: int) -> Any:
    """Return a device's host step of a maze id: in this process, or in worker processes.

    :param env_id: the gymnasium id
    :param contacts: MuJoCo's contacts
    :param workers: the host processes of the whole program (each device has its share of
        them, `device_share`); 1 steps in this process
    :param device: the index of the calling device
    """
    if workers <= 1:
        return MazeEnvBatch(env_id, contacts=contacts)
    factory = f"{MazeEnvBatch.__module__}:{MazeEnvBatch.__name__}"
    return HostWorkers(factory, device_share(workers), env_id=env_id, contacts=contacts)
