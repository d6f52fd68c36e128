"""The custom mazes v1 (MujocoMaze's kinematic Point) in JAX, on gymnax's interface.

One step is `perlin_rl.envs.mujoco_maze.env.MujocoMazeEnv.step` for the Point: the action
moves the point (`perlin_rl.envs.mujoco_maze.point`), the velocities are clipped, one physics
step of 0.02 s lets the remaining velocity move it too, then the manual wall collision
(`point_collision`) and the goal. With MuJoCo's contacts (the default, as the gymnasium env)
the physics step is MuJoCo's own C step on the host (`host_physics`: one callback for every
env of every lane), so whole episodes equal the gymnasium env's in float64. With
`contacts=False` it is MuJoCo's step with no contact acting, in closed form: the torso is a
free planar rigid body whose centre of mass sits off the joint origin, so the spin is constant
and the origin accelerates by `spin^2 R(heading) com` (the centripetal pull of the off-centre
mass), integrated with the same RK4; that is the gymnasium env built with `contacts=False`,
which PPO learns far less often (docs/jax.md, docs/results.md).
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct
from gymnax.environments import environment, spaces

from perlin_rl.envs.host_workers import HostWorkers
from perlin_rl.envs.maze_layout import CORNERS
from perlin_rl.envs.mujoco_maze.agents import POINT, POINT_VELOCITY_LIMIT
from perlin_rl.envs.mujoco_maze.batch import PointBatch, point_model
from perlin_rl.envs.mujoco_maze.collision import wall_segments
from perlin_rl.envs.mujoco_maze.corners import CELL_SIZE, corner_task
from perlin_rl.envs.mujoco_maze.env import RESET_NOISE, RESTITUTION
from perlin_rl.envs.mujoco_maze.structure import xy_limits
from perlin_rl.envs.registration import MAZE_MAX_EPISODE_STEPS
from perlin_rl.jax.envs.host_physics import device_share, host_call
from perlin_rl.jax.envs.point_collision import make_walls, resolve


@struct.dataclass
class PointMazeState(environment.EnvState):
    """The Point's MuJoCo state and the episode's goal.

    :ivar qpos: (x, y, heading)
    :ivar qvel: (vx, vy, spin)
    :ivar warm: MuJoCo's warm start `qacc_warmstart` (used with contacts only)
    :ivar settle: the state was just reset, and the gymnasium env's `reset` forwarded it
        (`mj_forward` writes the warm start): the host step does so first (`PointPhysics`)
    :ivar goal: the goal's (x, y)
    :ivar time: steps taken in the episode
    """

    qpos: jax.Array
    qvel: jax.Array
    warm: jax.Array
    settle: jax.Array
    goal: jax.Array
    time: int


@struct.dataclass
class PointMazeParams(environment.EnvParams):
    """The maze's parameters.

    :ivar max_steps_in_episode: the time limit (the gymnasium registry's)
    """

    max_steps_in_episode: int = MAZE_MAX_EPISODE_STEPS


@functools.cache
def point_physics(workers: int, device: int) -> Callable[..., tuple[np.ndarray, ...]]:
    """Return a device's host step of the v1 mazes: in this process, or in worker processes.

    One per process, worker count and device, shared by every env (and every lane) of that
    device; with `workers` > 1 the device has its share of them (`device_share`).

    :param workers: the host processes of the whole program; 1 steps in this process
    :param device: the index of the calling device
    """
    if workers <= 1:
        return PointBatch()
    factory = f"{PointBatch.__module__}:{PointBatch.__name__}"
    return HostWorkers(factory, device_share(workers))


@functools.cache
def torso_com() -> tuple[float, np.ndarray]:
    """Return the Point model's timestep and its torso's centre of mass in the body frame.

    Compiled by MuJoCo from the maze's own MJCF; raises if the model is not the free planar
    body the closed-form step assumes (RK4, no damping, armature or joint friction).
    """
    model = point_model()
    free = not (model.dof_damping.any() or model.dof_armature.any() or model.dof_frictionloss.any())
    if model.opt.integrator != mujoco.mjtIntegrator.mjINT_RK4 or not free or model.nv != 3:
        raise RuntimeError("the Point model is no longer a free planar RK4 body; update this port")
    return float(model.opt.timestep), np.asarray(model.body("torso").ipos[:2], dtype=np.float64)


def point_kinematics(qpos: jax.Array, qvel: jax.Array, action: jax.Array) -> tuple[jax.Array, ...]:
    """Return `(qpos, qvel)` after the action, before the physics step (numpy's `point`).

    :param qpos: (x, y, heading)
    :param qvel: (vx, vy, spin)
    :param action: (forward, turn), clipped to the action box
    """
    heading = qpos[2] + action[1]
    heading = jnp.where(heading < -jnp.pi, heading + 2.0 * jnp.pi, heading)
    heading = jnp.where(heading > jnp.pi, heading - 2.0 * jnp.pi, heading)
    x = qpos[0] + jnp.cos(heading) * action[0]
    y = qpos[1] + jnp.sin(heading) * action[0]
    limit = POINT_VELOCITY_LIMIT
    return jnp.stack([x, y, heading]), jnp.clip(qvel, -limit, limit)


def rk4_free_step(
    qpos: jax.Array, qvel: jax.Array, dt: float, com: jax.Array
) -> tuple[jax.Array, jax.Array]:
    """One RK4 step of the free torso: constant spin, the origin pulled by the off-centre mass.

    :param qpos: (x, y, heading)
    :param qvel: (vx, vy, spin)
    :param dt: the timestep
    :param com: the torso's centre of mass (x, y) in the body frame
    """

    def qacc(q: jax.Array, v: jax.Array) -> jax.Array:
        c, s = jnp.cos(q[2]), jnp.sin(q[2])
        pull = v[2] * v[2]
        return jnp.stack(
            [pull * (c * com[0] - s * com[1]), pull * (s * com[0] + c * com[1]), jnp.zeros(())]
        )

    k1q, k1v = qvel, qacc(qpos, qvel)
    k2q = qvel + dt / 2 * k1v
    k2v = qacc(qpos + dt / 2 * k1q, k2q)
    k3q = qvel + dt / 2 * k2v
    k3v = qacc(qpos + dt / 2 * k2q, k3q)
    k4q = qvel + dt * k3v
    k4v = qacc(qpos + dt * k3q, k4q)
    return (
        qpos + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q),
        qvel + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v),
    )


class PointMaze(environment.Environment[PointMazeState, PointMazeParams]):
    """`PerlinRL/MazeStatic-v1` or `PerlinRL/MazeRandomGoal-v1` (`CornerMazeV1`) in JAX.

    Observation `[x, y, heading, vx, vy, spin, 0.001 t]`, with `observe_goal` the goal's
    (x, y) appended; action (forward, turn) clipped to [-1, 1] x [-0.25, 0.25]; reward 1 within
    0.6 of the goal, which terminates (`info["is_success"]`), else -0.0001; truncation at 1000
    steps. Reset: MujocoMaze's noise (qpos uniform in +-0.1, qvel normal with std 0.1; the law
    of the gymnasium env, other numbers, as the generators differ); with `random_goal` the goal
    corner is drawn uniformly from the three each episode. Arrays are JAX's default float:
    float32, or float64 for an env built and run under `jax.enable_x64(True)`. The physics is
    the gymnasium env's built with the same `contacts` and `observe_velocity`.

    :param random_goal: draw the goal corner each episode (else the top-right one)
    :param observe_goal: append the goal to the observation; None: only with `random_goal`
        (the gymnasium env's default)
    :param contacts: MuJoCo's contacts, as the gymnasium env (its C step on the host); False:
        the contact-free closed-form step, pure JAX
    :param observe_velocity: the velocities in the observation; False writes zeros there
    :param host_workers: processes that step the MuJoCo physics (with contacts); 1 steps it in
        this process. None: one per core (the bindings hold the GIL, so threads would not)
    """

    def __init__(
        self,
        random_goal: bool = False,
        observe_goal: bool | None = None,
        contacts: bool = True,
        observe_velocity: bool = True,
        host_workers: int | None = None,
    ) -> None:
        super().__init__()
        self.host_workers = (os.cpu_count() or 1) if host_workers is None else host_workers
        self.random_goal = random_goal
        self.contacts = contacts
        self.observe_velocity = observe_velocity
        self.observe_goal = random_goal if observe_goal is None else observe_goal
        names = tuple(CORNERS) if random_goal else ("top_right",)
        tasks = [corner_task(name) for name in names]
        task = tasks[0]
        self.threshold = task.goals[0].threshold
        self.penalty = task.penalty
        self.goal_reward = task.goals[0].reward_scale
        self.goals = jnp.asarray(
            np.stack([t.goal_positions(CELL_SIZE)[0][:2] for t in tasks]), dtype=float
        )
        self.walls = make_walls(wall_segments(task.structure, CELL_SIZE, POINT.radius))
        self.limits = xy_limits(task.structure, CELL_SIZE)
        dt, com = torso_com()
        self.dt = dt
        self.com = jnp.asarray(com, dtype=float)

    @property
    def default_params(self) -> PointMazeParams:
        """The 1000-step limit of the gymnasium registry."""
        return PointMazeParams()

    def step_env(
        self, key: jax.Array, state: PointMazeState, action: jax.Array, params: PointMazeParams
    ) -> tuple[jax.Array, PointMazeState, jax.Array, jax.Array, dict[str, Any]]:
        """One step of the gymnasium env (see the module docstring).

        :param key: unused (the step is deterministic)
        :param state: the current state
        :param action: (forward, turn); clipped to the box
        :param params: the env's parameters
        :return: (obs, state, reward, terminated, info)
        """
        box = self.action_space(params)
        action = jnp.clip(jnp.reshape(action, (2,)), box.low, box.high)
        if self.contacts:
            shape = jax.ShapeDtypeStruct(state.qpos.shape, state.qpos.dtype)
            qpos, qvel, warm = host_call(
                functools.partial(point_physics, self.host_workers),
                (shape, shape, shape),
                state.qpos,
                state.qvel,
                state.warm,
                state.settle,
                action,
            )
            xy = qpos[:2]
        else:
            qpos, qvel = point_kinematics(state.qpos, state.qvel, action)
            qpos, qvel = rk4_free_step(qpos, qvel, self.dt, self.com)
            xy, _ = resolve(self.walls, state.qpos[:2], qpos[:2], RESTITUTION)
            qpos, warm = jnp.concatenate([xy, qpos[2:]]), state.warm
        state = PointMazeState(
            qpos=qpos,
            qvel=qvel,
            warm=warm,
            settle=jnp.zeros_like(state.settle),
            goal=state.goal,
            time=state.time + 1,
        )
        reached = jnp.linalg.norm(xy - state.goal) <= self.threshold
        reward = jnp.where(reached, self.goal_reward, self.penalty)
        return self.get_obs(state), state, reward, reached, {"is_success": reached}

    def reset_env(
        self, key: jax.Array, params: PointMazeParams
    ) -> tuple[jax.Array, PointMazeState]:
        """Start at the origin with MujocoMaze's reset noise; draw the goal corner.

        :param key: the PRNG key of this reset
        :param params: the env's parameters
        """
        k_pos, k_vel, k_goal = jax.random.split(key, 3)
        qpos = jax.random.uniform(k_pos, (3,), minval=-RESET_NOISE, maxval=RESET_NOISE)
        qvel = jax.random.normal(k_vel, (3,)) * RESET_NOISE
        goal = self.goals[jax.random.randint(k_goal, (), 0, self.goals.shape[0])]
        # mj_resetData zeroes the warm start, then set_state forwards: settle.
        state = PointMazeState(
            qpos=qpos,
            qvel=qvel,
            warm=jnp.zeros_like(qvel),
            settle=jnp.asarray(True),
            goal=goal,
            time=0,
        )
        return self.get_obs(state), state

    def get_obs(self, state: PointMazeState, params: Any = None, key: Any = None) -> jax.Array:
        """Return `[qpos, qvel, 0.001 t]`, then the goal with `observe_goal`.

        :param state: the state
        :param params: unused
        :param key: unused
        """
        qvel = state.qvel if self.observe_velocity else jnp.zeros_like(state.qvel)
        parts = [state.qpos, qvel, jnp.reshape(state.time * 0.001, (1,))]
        if self.observe_goal:
            parts.append(state.goal)
        return jnp.concatenate(parts)

    @property
    def name(self) -> str:
        """The gymnasium id."""
        return "PerlinRL/MazeRandomGoal-v1" if self.random_goal else "PerlinRL/MazeStatic-v1"

    @property
    def num_actions(self) -> int:
        """Two: forward and turn."""
        return 2

    def action_space(self, params: PointMazeParams | None = None) -> spaces.Box:
        """Return the Point's actuator box, [-1, 1] x [-0.25, 0.25]."""
        return spaces.Box(jnp.array([-1.0, -0.25]), jnp.array([1.0, 0.25]), (2,), float)

    def observation_space(self, params: PointMazeParams | None = None) -> spaces.Box:
        """Return the gymnasium env's bounds: maze extent, pi, 1.2 times the velocity limit."""
        speed = POINT_VELOCITY_LIMIT * 1.2
        xmin, xmax, ymin, ymax = self.limits
        high = [xmax, ymax, np.pi, speed, speed, speed, np.inf] + [np.inf] * (2 * self.observe_goal)
        low = [xmin, ymin, -np.pi, -speed, -speed, -speed, -np.inf]
        low += [-np.inf] * (2 * self.observe_goal)
        return spaces.Box(jnp.array(low), jnp.array(high), (len(high),), float)
