"""The mazes' steps for a batch of envs on the host: MuJoCo's C step, contacts included.

Framework-free (numpy and mujoco): the JAX mazes call them from their compiled programs
(`perlin_rl.jax.envs.point_maze`, `perlin_rl.jax.envs.maze_host`), each env's state held as
arrays by the caller.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import threading
from collections.abc import Iterator

import mujoco
import numpy as np

from perlin_rl.envs.mujoco_maze.agents import HOST_AGENTS, POINT
from perlin_rl.envs.mujoco_maze.builder import build_maze
from perlin_rl.envs.mujoco_maze.collision import WallCollider, wall_segments
from perlin_rl.envs.mujoco_maze.corners import CELL_SIZE, corner_task
from perlin_rl.envs.mujoco_maze.env import RESTITUTION
from perlin_rl.envs.mujoco_maze.point import point_kinematics_many

_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS | mujoco.mjtState.mjSTATE_WARMSTART


class MjStates:
    """One MuJoCo model, and MjData to step any batch of its states on the host.

    What a gymnasium MuJoCo env carries from one step to the next is its MjData's physics state
    and the warm start (`qacc_warmstart`, which `mj_forward` and `mj_step` write and the
    constraint solver starts from: with contacts, another warm start changes a result in its
    last bits, and contact dynamics grow such a difference into another trajectory). `load`
    sets exactly that state, so from the same arrays and the same calls an MjData here gives
    the numbers of the env's own, bit for bit.

    The model must have no actuator state, plugin or mocap body, and its applied forces and
    equality flags stay at their defaults: nothing else is set. Controls are the caller's to
    set before each step (the Ant's env step sets them; the Point's action sets qpos).

    :param model: the compiled model (copied: the host keeps its own)
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = copy.copy(model)
        if self.model.na or self.model.nmocap or self.model.nplugin:
            raise ValueError(
                "MjStates sets qpos, qvel and the warm start only; the model has "
                f"{self.model.na} actuator states, {self.model.nmocap} mocap bodies and "
                f"{self.model.nplugin} plugins; choose one of: a model with none"
            )
        self.nq, self.nv = self.model.nq, self.model.nv
        if mujoco.mj_stateSize(self.model, _STATE) != 1 + self.nq + 2 * self.nv:
            raise ValueError("unexpected MuJoCo state layout; update MjStates for this MuJoCo")
        # XLA may call from several threads at once (one per device), each taking a pool of
        # MjData from here for the call. Not a threading.local: XLA's threads enter Python
        # with a transient thread state, whose end would free MjData with no thread state.
        self._pools: list[list[mujoco.MjData]] = []
        self._lock = threading.Lock()

    @contextlib.contextmanager
    def datas(self, n: int) -> Iterator[list[mujoco.MjData]]:
        """Lend `n` MjData of this model for one batch (returned to the pool afterwards)."""
        with self._lock:
            pool = self._pools.pop() if self._pools else []
        pool.extend(mujoco.MjData(self.model) for _ in range(n - len(pool)))
        try:
            yield pool[:n]
        finally:
            with self._lock:
                self._pools.append(pool)

    def load(self, d: mujoco.MjData, qpos: np.ndarray, qvel: np.ndarray, warm: np.ndarray) -> None:
        """Set an MjData's whole state: qpos, qvel and warm start (time 0)."""
        self.set_row(d, np.concatenate([[0.0], qpos, qvel, warm]))

    def set_row(self, d: mujoco.MjData, row: np.ndarray) -> None:
        """Set an MjData's state from a row `[time, qpos, qvel, warm start]`."""
        mujoco.mj_setState(self.model, d, row, _STATE)

    def get_row(self, d: mujoco.MjData, row: np.ndarray) -> None:
        """Write an MjData's state into a row `[time, qpos, qvel, warm start]`."""
        mujoco.mj_getState(self.model, d, row, _STATE)

    def split(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return qpos, qvel and warm start of state rows (copies)."""
        nq, nv = self.nq, self.nv
        qpos, qvel, warm = (
            rows[:, 1 : 1 + nq],
            rows[:, 1 + nq : 1 + nq + nv],
            rows[:, 1 + nq + nv :],
        )
        return qpos.copy(), qvel.copy(), warm.copy()

    def forward(self, d: mujoco.MjData) -> None:
        """`mj_forward`, as a gymnasium env's `set_state` calls it."""
        mujoco.mj_forward(self.model, d)

    def step(self, d: mujoco.MjData) -> None:
        """One `mj_step`."""
        mujoco.mj_step(self.model, d)


@functools.cache
def point_model() -> mujoco.MjModel:
    """Return the v1 mazes' MuJoCo model (the goal is no geom, so one model serves all goals)."""
    return mujoco.MjModel.from_xml_string(
        build_maze("Point", corner_task("top_right"), CELL_SIZE).xml
    )


class PointBatch:
    """The gymnasium maze's Point step with MuJoCo's contacts, for a batch of envs on the host.

    Per env the calls of `MujocoMazeEnv.step` in their order, with its own numpy functions:
    the kinematics (`perlin_rl.envs.mujoco_maze.point`), `set_state` (`mj_forward`),
    `mj_step`, the manual wall collision (`WallCollider`) and, after a bounce, `mj_forward`
    again. So from the same state (qpos, qvel, warm start) and action it gives the env's
    numbers bit for bit. The kinematics and the collision run over all envs at once, with the
    same elementwise arithmetic (`point_kinematics_many`, `WallCollider.resolve_many`).
    """

    def __init__(self) -> None:
        self.physics = MjStates(point_model())
        task = corner_task("top_right")
        self.collider = WallCollider(wall_segments(task.structure, CELL_SIZE, POINT.radius))

    def __call__(
        self,
        qpos: np.ndarray,
        qvel: np.ndarray,
        warm: np.ndarray,
        settle: np.ndarray,
        action: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Step every env once.

        :param qpos: (n, 3) the state after the previous step
        :param qvel: (n, 3)
        :param warm: (n, 3) the warm start after the previous step
        :param settle: (n,) the state was just reset: forward it first, as `reset` does
        :param action: (n, 2) float64 actions, already clipped to the box
        :return: qpos, qvel and warm start after the step (and any bounce)
        """
        physics, n = self.physics, len(qpos)
        moved_qpos, moved_qvel = point_kinematics_many(qpos, qvel, action)
        start = np.concatenate([np.zeros((n, 1)), moved_qpos, moved_qvel, warm], axis=1)
        out = np.empty_like(start)
        with physics.datas(n) as datas:
            for i in np.flatnonzero(settle):
                physics.load(datas[i], qpos[i], qvel[i], warm[i])
                physics.forward(datas[i])
                start[i, -physics.nv :] = datas[i].qacc_warmstart
            for i, d in enumerate(datas):
                physics.set_row(d, start[i])
                physics.forward(d)
                physics.step(d)
                physics.get_row(d, out[i])
            new_qpos, new_qvel, new_warm = physics.split(out)
            near = np.flatnonzero(self.collider.may_cross(qpos[:, :2], new_qpos[:, :2]))
            ends, hits = self.collider.resolve_many(qpos[near, :2], new_qpos[near, :2], RESTITUTION)
            for i, end in zip(near[hits], ends[hits], strict=True):
                d = datas[i]
                d.qpos[:2] = new_qpos[i, :2] = end
                physics.forward(d)
                new_warm[i] = d.qacc_warmstart
        return new_qpos, new_qvel, new_warm


class MazeEnvBatch:
    """Any MujocoMaze Point or Ant env's own `step`, for a batch of envs on the host.

    One gymnasium env of the id is kept; for each env of the batch its state (qpos, qvel, warm
    start) is loaded into an MjData of the pool, which the env is pointed at, and the env's
    own `step` runs: the Point's kinematics or the Ant's torques (set by the step itself),
    physics with contacts (blocks, balls), the manual collision, the task's reward and
    termination. So the numbers are the env's, bit for bit, for every task; the price is the
    env's Python per env and step. The Swimmer is refused (see `HOST_AGENTS`).

    :param env_id: a ``MujocoMaze/Point...`` or ``MujocoMaze/Ant...`` id
    :param env_kwargs: its keyword arguments (e.g. ``contacts``)
    """

    def __init__(self, env_id: str, **env_kwargs: object) -> None:
        import gymnasium as gym

        import perlin_rl.envs  # noqa: F401  (registers the ids)

        self.env = gym.make(env_id, **env_kwargs).unwrapped
        if self.env.agent.name not in HOST_AGENTS:
            raise ValueError(
                f"{env_id!r} is a {self.env.agent.name} maze; choose one of: "
                "MujocoMaze/Point* and MujocoMaze/Ant* ids"
            )
        self.physics = MjStates(self.env.model)
        self.obs_dim = int(self.env.observation_space.shape[0])

    def reset_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the env's qpos and qvel before reset noise (`init_qpos`, zeros)."""
        return self.env.init_qpos.copy(), self.env.init_qvel.copy()

    def __call__(
        self,
        qpos: np.ndarray,
        qvel: np.ndarray,
        warm: np.ndarray,
        settle: np.ndarray,
        time: np.ndarray,
        action: np.ndarray,
    ) -> tuple[np.ndarray, ...]:
        """Step every env once (as `PointBatch`, and the task's reward and observation).

        :param time: (n,) the steps taken in each env's episode
        :return: qpos, qvel, warm start, observation, reward, terminated, is_success
        """
        env, physics, n = self.env, self.physics, len(qpos)
        outs = [np.empty_like(qpos), np.empty_like(qvel), np.empty_like(warm)]
        obs = np.empty((n, self.obs_dim))
        reward, terminated, success = np.empty(n), np.empty(n, bool), np.empty(n, bool)
        with physics.datas(n) as datas:
            for i, d in enumerate(datas):
                physics.load(d, qpos[i], qvel[i], warm[i])
                if settle[i]:
                    physics.forward(d)
                env.data, env.t = d, int(time[i])
                obs[i], reward[i], terminated[i], _, info = env.step(action[i])
                success[i] = info["is_success"]
                outs[0][i], outs[1][i], outs[2][i] = d.qpos, d.qvel, d.qacc_warmstart
        return (*outs, obs, reward, terminated, success)
