"""The gymnasium env of mujoco-maze 0.2.0: one agent in one task's maze, on ``mujoco`` 3.

One env step is upstream's ``MazeEnv.step``: the agent's step (Point: :mod:`.point` and one
physics step; Ant, Swimmer: torques for ``frame_skip`` physics steps), the Point's manual wall
collision, then the task's reward and termination on the new observation.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np

from perlin_rl.envs.mujoco_maze.agents import AGENT_SPECS, POINT_VELOCITY_LIMIT
from perlin_rl.envs.mujoco_maze.builder import build_maze
from perlin_rl.envs.mujoco_maze.collision import WallCollider, wall_segments
from perlin_rl.envs.mujoco_maze.point import point_kinematics
from perlin_rl.envs.mujoco_maze.render import TopDownPainter
from perlin_rl.envs.mujoco_maze.structure import xy_limits
from perlin_rl.envs.mujoco_maze.tasks import AGENTS, TaskSpec, dense_variant, task_spec

RESTITUTION = 0.8
"""Upstream's ``restitution_coef``: the share of the move past a wall that bounces back."""
CTRL_COST_WEIGHT = 1e-4
"""The Ant's and Swimmer's control cost per squared torque (upstream's ``ctrl_cost_weight``)."""
RESET_NOISE = 0.1
"""The half-width (qpos, uniform) and std (qvel, Gaussian; Swimmer: uniform) of reset noise."""


class MujocoMazeEnv(gym.Env):
    """An agent in a maze of mujoco-maze 0.2.0 (``MujocoMaze/<Agent><Task>-v<k>``).

    **Action.** The agent's actuator box, clipped to it: Point ``(forward, turn)`` in
    ``[-1, 1] x [-0.25, 0.25]`` (position and heading increments, so ``actions_are`` is
    ``"velocity"``); Ant eight torques in ``[-30, 30]``; Swimmer two in ``[-1, 1]``.

    **Observation.** ``[qpos[:3], balls' and blocks' positions (if the task observes them),
    the rest of the agent's qpos and qvel, 0.001 * t]``; Point: ``[x, y, heading, vx, vy,
    vheading, 0.001 t]``.

    **Reward.** The task's (:class:`.tasks.TaskSpec`: sparse goal reward with a -1e-4 step
    penalty, zero, or dense) plus ``inner_reward_scaling`` times the agent's own (Ant,
    Swimmer: xy speed minus 1e-4 of the squared torques; Point: 0).

    **Episode.** Starts at the robot cell with upstream's reset noise; terminates when a goal
    (or, in Billiard, the ball) is within the goal's threshold; ``info["is_success"]`` is True
    when that goal is a primary goal (reward scale 1); the registry truncates at 1000 steps.

    :param agent: ``"Point"``, ``"Ant"`` or ``"Swimmer"``.
    :param task: an upstream task name (see :data:`.tasks.TASKS`) or a :class:`TaskSpec`.
    :param version: the task's reward variant (the ``-v<k>`` of upstream's id); ignored for a
        :class:`TaskSpec`.
    :param dense: use the task's real dense variant (:func:`.tasks.dense_variant`: minus the
        distance to the goal over the scale) instead of ``version``.
    :param scale: the cell size; None: upstream's for this agent and task.
    :param restitution: the Point's wall bounce (upstream's 0.8).
    :param contacts: MuJoCo's contacts (the floor's friction, the agent pressing into walls,
        blocks and balls), as upstream; False switches them off (``mjDSBL_CONTACT``), which for
        the Point leaves its manual wall collision and a contact-free physics step: the step of
        the jax engine's Point maze (``perlin_rl.jax.envs.point_maze``).
    :param render_mode: None or ``"rgb_array"`` (a top-down picture, :mod:`.render`).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        agent: str = "Point",
        task: str | TaskSpec = "UMaze",
        version: int = 0,
        dense: bool = False,
        scale: float | None = None,
        restitution: float = RESTITUTION,
        contacts: bool = True,
        render_mode: str | None = None,
    ) -> None:
        if agent not in AGENT_SPECS:
            raise ValueError(f"unknown maze agent '{agent}'; choose one of: {', '.join(AGENTS)}")
        if isinstance(task, TaskSpec):
            spec = task
        else:
            spec = dense_variant(task) if dense else task_spec(task, version)
        if scale is None:
            scale = spec.scale_for(agent)
            if scale is None:
                ok = [a for a in AGENTS if spec.scale_for(a) is not None]
                raise ValueError(
                    f"upstream has no {agent} in task {spec.name}; choose one of: {', '.join(ok)}"
                )
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"unknown render_mode '{render_mode}'; choose one of: rgb_array")
        self.agent = AGENT_SPECS[agent]
        self.task = spec
        self.scale = float(scale)
        self.restitution = restitution
        self.render_mode = render_mode
        self.actions_are = self.agent.actions_are
        self.maze = build_maze(agent, spec, self.scale)
        self.model = mujoco.MjModel.from_xml_string(self.maze.xml)
        self.contacts = contacts
        if not contacts:
            self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        self.data = mujoco.MjData(self.model)
        self.init_qpos = self.model.qpos0.copy()
        self.init_qvel = np.zeros(self.model.nv)
        self.goals = spec.goal_positions(self.scale)
        self.collider = (
            WallCollider(wall_segments(spec.structure, self.scale, self.agent.radius))
            if self.agent.manual_collision
            else None
        )
        self._bodies = [self.model.body(n).id for n in self._observed_bodies()]
        self._dt = self.model.opt.timestep * self.agent.frame_skip
        self.t = 0
        low, high = self.model.actuator_ctrlrange.T.astype(np.float32)
        self.action_space = gym.spaces.Box(low, high, dtype=np.float32)
        self._low, self._high = low.astype(np.float64), high.astype(np.float64)
        self.observation_space = self._observation_space()
        self._painter: TopDownPainter | None = None

    def _observed_bodies(self) -> list[str]:
        return list(self.maze.balls if self.task.observe_balls else ()) + list(
            self.maze.movable if self.task.observe_blocks else ()
        )

    def _observation_space(self) -> gym.spaces.Box:
        mujoco.mj_forward(self.model, self.data)
        n = self._obs().shape[0]
        high = np.full(n, np.inf)
        if self.agent.name == "Point":
            # Upstream writes the Point's own bounds over the first six entries even when
            # blocks or balls are observed in between; kept as upstream.
            high[:6] = [np.inf, np.inf, np.pi] + [POINT_VELOCITY_LIMIT * 1.2] * 3
        low = -high
        low[0], high[0], low[1], high[1] = xy_limits(self.task.structure, self.scale)
        return gym.spaces.Box(low, high, dtype=np.float64)

    def _obs(self) -> np.ndarray:
        d = self.data
        inner = np.concatenate([d.qpos[: self.agent.n_qpos], d.qvel[: self.agent.n_qvel]])
        extra = [d.xpos[b] for b in self._bodies]
        return np.concatenate([inner[:3], *extra, inner[3:], [self.t * 0.001]])

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start at the robot cell with upstream's reset noise; seed with ``seed``."""
        super().reset(seed=seed)
        self.t = 0
        rng = self.np_random
        mujoco.mj_resetData(self.model, self.data)
        qpos = self.init_qpos + rng.uniform(-RESET_NOISE, RESET_NOISE, self.model.nq)
        if self.agent.n_qpos is None:  # Swimmer: everything noised, velocities uniform
            qvel = self.init_qvel + rng.uniform(-RESET_NOISE, RESET_NOISE, self.model.nv)
        else:
            qvel = self.init_qvel + rng.standard_normal(self.model.nv) * RESET_NOISE
            qpos[self.agent.n_qpos :] = self.init_qpos[self.agent.n_qpos :]
            qvel[self.agent.n_qvel :] = 0.0
        self.set_state(qpos, qvel)
        return self._obs(), {"position": self.data.qpos[:2].copy(), "is_success": False}

    def set_state(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Set the whole state and recompute positions, as gym's ``MujocoEnv.set_state``."""
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        mujoco.mj_forward(self.model, self.data)

    def check_action(self, action: np.ndarray) -> np.ndarray:
        """Return the action as float64 clipped to the box.

        :raises ValueError: a wrong shape or a non-finite entry.
        """
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"action of shape {a.shape} for {self.agent.name}; choose one of: "
                f"shape {self.action_space.shape}"
            )
        if not np.isfinite(a).all():
            raise ValueError(f"action {a.tolist()} is not finite; choose one of: finite numbers")
        return np.minimum(np.maximum(a, self._low), self._high)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One upstream env step (see the module docstring)."""
        a = self.check_action(action)
        self.t += 1
        m, d = self.model, self.data
        info: dict[str, Any] = {}
        if self.agent.name == "Point":
            old = d.qpos[:2].copy()
            self.set_state(*point_kinematics(d.qpos, d.qvel, a))
            mujoco.mj_step(m, d)
            inner = 0.0
            bounced = self.collider.resolve(old, d.qpos[:2].copy(), self.restitution)
            if bounced is not None:
                d.qpos[:2] = bounced
                mujoco.mj_forward(m, d)
        else:
            before = d.qpos[:2].copy()
            d.ctrl[:] = a
            mujoco.mj_step(m, d, nstep=self.agent.frame_skip)
            forward = float(np.linalg.norm((d.qpos[:2] - before) / self._dt))
            ctrl = CTRL_COST_WEIGHT * float(np.square(a).sum())
            inner = forward - ctrl
            info.update(reward_forward=forward, reward_ctrl=-ctrl)
        obs = self._obs()
        reached = self.task.reached(obs, self.goals)
        outer = self.task.outer_reward(obs, self.scale, self.goals, reached)
        reward = self.task.inner_reward_scaling * inner + outer
        terminated = any(reached)
        info["position"] = d.qpos[:2].copy()
        info["is_success"] = any(
            hit and g.reward_scale == 1.0 for hit, g in zip(reached, self.task.goals, strict=True)
        )
        return obs, float(reward), terminated, False, info

    def render(self) -> np.ndarray | None:
        """Return a top-down ``(H, W, 3)`` uint8 picture in ``rgb_array`` mode, else None."""
        if self.render_mode != "rgb_array":
            return None
        if self._painter is None:
            self._painter = TopDownPainter(self.task.structure, self.scale)
        d = self.data
        heading = float(d.qpos[2]) if self.agent.name == "Point" else None
        goals = [(p, g.threshold, g.rgb) for p, g in zip(self.goals, self.task.goals, strict=True)]
        return self._painter.draw(
            d.qpos[:2],
            heading,
            goals,
            blocks=[d.xpos[self.model.body(n).id] for n in self.maze.movable],
            balls=[d.xpos[self.model.body(n).id] for n in self.maze.balls],
        )
