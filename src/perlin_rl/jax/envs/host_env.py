"""A gymnax env whose envs live on the host, in a batched simulator (envpool's DMC ports).

The envs' state is the host pool's, not arrays: each JAX call site (training, evaluation) has
an env object of its own, and its one callback per step hands the whole vmapped batch (every
lane's every env, in a fixed order) to the pool, which steps them all in one call. Under
`train_many`'s shard_map each device has a pool of its own lanes' envs, stepped from its own
thread while the other devices compute. The program's data dependencies (each step's actions
depend on the previous step's observations) order a device's calls; a step counter per env
checks that the host saw every step once, in order.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from time import perf_counter
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct
from gymnax.environments import environment, spaces

from perlin_rl.envs.dm_control_pool import DmControlPool
from perlin_rl.envs.dmc_pool import DM_CONTROL_TASKS, DMC_EPISODE_STEPS, DmcPool, dmc_spaces
from perlin_rl.jax.base import device_index
from perlin_rl.jax.envs.host_physics import calling_device, device_share

HostPool = Any
"""A batched host simulator with `reset() -> obs`, `step(actions) -> (obs, reward,
terminated, truncated, final_obs)` and `close()` over `n` envs
(`perlin_rl.envs.dmc_pool.DmcPool`, `perlin_rl.envs.dm_control_pool.DmControlPool`)."""


@struct.dataclass
class HostEnvState(environment.EnvState):
    """What JAX holds of a host env: its step in the episode (the host holds the rest).

    :ivar time: steps taken in the episode
    """

    time: int


@struct.dataclass
class HostEnvParams(environment.EnvParams):
    """The host env's parameters.

    :ivar max_steps_in_episode: the task's episode length (for the evaluation's rollout)
    """

    max_steps_in_episode: int = DMC_EPISODE_STEPS


class HostEnv(environment.Environment[HostEnvState, HostEnvParams]):
    """Envs of one task stepped on the host, every lane's at once.

    At a device's first reset a pool of exactly its batch's envs is built, each env seeded from
    its reset key, so a lane's numbers do not depend on the lanes beside it; later resets reset
    every env of that pool. `step` ends episodes as gymnasium does under SB3 (the reset
    observation back, the final one in `info["final_observation"]`), so gymnax's own
    auto-reset is not used.

    :param make_pool: builds the host pool from the envs' seeds
    :param obs_dim: the flat observation's size
    :param action_low: the action box's lower bounds
    :param action_high: the action box's upper bounds
    :param name: the env's id
    :ivar build_seconds: the wall seconds spent building pools so far, each with its first
        reset (inside the program's calls; devices building at once count once)
    """

    def __init__(
        self,
        make_pool: Callable[[list[int]], HostPool],
        obs_dim: int,
        action_low: np.ndarray,
        action_high: np.ndarray,
        name: str,
    ) -> None:
        super().__init__()
        self.make_pool = make_pool
        self.obs_dim = obs_dim
        self.low = np.asarray(action_low, np.float32)
        self.high = np.asarray(action_high, np.float32)
        self._name = name
        self._pools: dict[int, HostPool] = {}
        self._elapsed: dict[int, np.ndarray] = {}
        self._lock = threading.Lock()
        self._building, self._build_start = 0, 0.0
        self.build_seconds = 0.0

    def twin(self) -> HostEnv:
        """Return an env of the same task with a pool of its own (another call site's)."""
        return HostEnv(self.make_pool, self.obs_dim, self.low, self.high, self._name)

    def __deepcopy__(self, memo: dict[int, Any]) -> HostEnv:
        # rejax's `create` deep-copies its config: a copy is a twin (no pool, no lock shared).
        return self.twin()

    def fresh(self) -> None:
        """Close the pools, so that the next resets build them for their batch (a new call).

        Each pool ends its envs here (dm_control's their worker processes): the env outlives
        its program (XLA's callbacks hold it), its envs and their memory must not.
        """
        with self._lock:
            pools = list(self._pools.values())
            self._pools.clear()
            self._elapsed.clear()
        for pool in pools:
            pool.close()

    @property
    def default_params(self) -> HostEnvParams:
        """The suite's 1000-step episodes."""
        return HostEnvParams()

    # -- host side -----------------------------------------------------------------------

    # A device's calls come one after the other (from whichever XLA thread serves it): its
    # pool and step counters are its own; the lock guards only the dicts that hold them.

    def _host_reset(self, device: np.ndarray, key_data: np.ndarray) -> tuple[np.ndarray, ...]:
        index = calling_device(device)
        rows = np.asarray(key_data).reshape(-1, np.shape(key_data)[-1])
        with self._lock:
            pool = self._pools.get(index)
        if pool is None or pool.n != len(rows):
            # Each env's seed is its own key's: a lane's envs whatever lanes run beside it.
            seeds = [int((int(r[0]) * 2654435761 + int(r[-1])) % 2**31) for r in rows]
            self._count_build(+1)
            try:
                pool = self.make_pool(seeds)
                # The first reset is part of the build: dm_control's pool builds its envs then.
                obs = pool.reset()
            finally:
                self._count_build(-1)
            with self._lock:
                self._pools[index] = pool
        else:
            obs = pool.reset()
        with self._lock:
            self._elapsed[index] = np.zeros(len(rows), np.int64)
        lead = np.shape(key_data)[:-1]
        return obs.reshape(*lead, -1).astype(np.float32), np.zeros(lead, np.int32)

    def _count_build(self, change: int) -> None:
        # The wall time during which some device builds its pool.
        with self._lock:
            if self._building == 0:
                self._build_start = perf_counter()
            self._building += change
            if self._building == 0:
                self.build_seconds += perf_counter() - self._build_start

    def _host_step(
        self, device: np.ndarray, time: np.ndarray, action: np.ndarray
    ) -> tuple[np.ndarray, ...]:
        index = calling_device(device)
        lead = np.shape(time)
        flat_time = np.asarray(time).reshape(-1)
        with self._lock:
            pool, elapsed = self._pools.get(index), self._elapsed.get(index)
        if pool is None or elapsed is None or pool.n != len(flat_time):
            raise RuntimeError(
                f"host env {self._name} stepped before its reset, or with a batch of "
                f"{len(flat_time)} envs for a pool of another size"
            )
        if not np.array_equal(flat_time, elapsed):
            raise RuntimeError(
                f"host env {self._name} got a step out of order (the program's steps and "
                "the host's disagree): a callback was repeated or reordered"
            )
        actions = np.asarray(action, np.float64).reshape(len(flat_time), -1)
        obs, reward, terminated, truncated, final = pool.step(actions)
        done = terminated | truncated
        with self._lock:
            self._elapsed[index] = np.where(done, 0, elapsed + 1)
        out = (
            obs.reshape(*lead, -1).astype(np.float32),
            reward.reshape(lead).astype(np.float32),
            terminated.reshape(lead),
            truncated.reshape(lead),
            final.reshape(*lead, -1).astype(np.float32),
        )
        return out

    # -- JAX side ------------------------------------------------------------------------

    def reset(
        self, key: jax.Array, params: HostEnvParams | None = None
    ) -> tuple[jax.Array, HostEnvState]:
        """Reset this env (under vmap: every env of the batch, in one host call)."""
        return self.reset_env(key, params or self.default_params)

    def reset_env(self, key: jax.Array, params: HostEnvParams) -> tuple[jax.Array, HostEnvState]:
        """Start an episode on the host; the first reset builds the pool (see the class)."""
        result = (
            jax.ShapeDtypeStruct((self.obs_dim,), jnp.float32),
            jax.ShapeDtypeStruct((), jnp.int32),
        )
        obs, time = jax.pure_callback(
            self._host_reset,
            result,
            device_index(),
            jax.random.key_data(key),
            vmap_method="broadcast_all",
        )
        return obs, HostEnvState(time=time)

    def step(
        self,
        key: jax.Array,
        state: HostEnvState,
        action: jax.Array,
        params: HostEnvParams | None = None,
    ) -> tuple[jax.Array, HostEnvState, jax.Array, jax.Array, jax.Array, dict[str, Any]]:
        """Step on the host; an ended episode restarts there at once (see the class).

        :return: (obs, state, reward, terminated, truncated, info) as gymnax's `step`, with
            `info["final_observation"]` and `info["is_success"]` (False: DMC has none)
        """
        result = (
            jax.ShapeDtypeStruct((self.obs_dim,), jnp.float32),
            jax.ShapeDtypeStruct((), jnp.float32),
            jax.ShapeDtypeStruct((), jnp.bool_),
            jax.ShapeDtypeStruct((), jnp.bool_),
            jax.ShapeDtypeStruct((self.obs_dim,), jnp.float32),
        )
        executed = jnp.clip(action, self.low, self.high)
        obs, reward, terminated, truncated, final = jax.pure_callback(
            self._host_step,
            result,
            device_index(),
            state.time,
            executed,
            vmap_method="broadcast_all",
        )
        done = terminated | truncated
        state = HostEnvState(time=jnp.where(done, 0, state.time + 1))
        info = {
            "is_success": jnp.zeros((), bool),
            "terminated": terminated,
            "truncated": truncated,
            "final_observation": final,
        }
        return obs, state, reward, terminated, truncated, info

    def step_env(self, *args: Any) -> Any:
        """Not used: `step` is the host's whole step (gymnax's auto-reset is the host's)."""
        raise NotImplementedError("HostEnv steps through `step`")

    @property
    def name(self) -> str:
        """The env's id."""
        return self._name

    @property
    def num_actions(self) -> int:
        """The action's size."""
        return int(self.low.shape[0])

    def action_space(self, params: HostEnvParams | None = None) -> spaces.Box:
        """Return the task's action box."""
        return spaces.Box(jnp.asarray(self.low), jnp.asarray(self.high), self.low.shape, float)

    def observation_space(self, params: HostEnvParams | None = None) -> spaces.Box:
        """Return the unbounded flat observation box, as dm_control's."""
        return spaces.Box(-jnp.inf, jnp.inf, (self.obs_dim,), float)


def dmc_host_env(task: str, threads: int = 0) -> HostEnv:
    """Return a host env of a `dmc` task: envpool's port, or dm_control's own envs.

    dm_control's own envs step the tasks whose envpool port differs from them
    (`DM_CONTROL_TASKS`).

    :param task: the suite's task name, e.g. ``"cheetah-run"``
    :param threads: each device's pool's envpool threads, or dm_control's worker processes;
        0: the device's share of the cores (`device_share`), in worker processes for
        dm_control (whose step holds the GIL)
    """
    size, low, high = dmc_spaces(task)
    if task in DM_CONTROL_TASKS:
        make_pool = functools.partial(_dm_control_pool, task, threads)
    else:
        make_pool = functools.partial(_envpool_pool, task, threads)
    return HostEnv(make_pool, size, low, high, f"dmc/{task}")


def _envpool_pool(task: str, threads: int, seeds: list[int]) -> DmcPool:
    return DmcPool(task, seeds, threads=threads or device_share())


def _dm_control_pool(task: str, workers: int, seeds: list[int]) -> DmControlPool:
    return DmControlPool(task, seeds, processes=workers or device_share())
