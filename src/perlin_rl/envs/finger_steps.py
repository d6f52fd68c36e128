"""The finger tasks' steps with dm_control's physics step and flat sensor reads.

A gymnasium step of `dmc/finger-spin` or `dmc/finger-turn_hard` goes through dm_control's
`Environment.step`, shimmy's conversion, gymnasium's wrappers and dm_control's named indexing
of the sensors, which cost several times the MuJoCo step itself. `FingerSteps` takes the
same step on the same env: dm_control's `before_step` and legacy `Physics.step` (the same
MuJoCo calls, and its check of MuJoCo's warnings), then the task's observation and reward read
from the sensor data by precomputed addresses, with the same numpy operations, so every number
is the gymnasium env's bit for bit. Resets stay the gymnasium env's (dm_control's random joint
angles and targets, from its own RandomState).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

FINGER_TASKS: frozenset[str] = frozenset({"finger-spin", "finger-turn_hard"})
"""The `dmc` tasks `FingerSteps` steps."""


class FingerSteps:
    """The steps of one finger env after its gymnasium reset, as its `env.step` takes them.

    :param env: a `make_single_env` env of a `FINGER_TASKS` task; reset it (through
        gymnasium) before the first step and after an episode's end, then call `started`
    """

    def __init__(self, env: gym.Env) -> None:
        import mujoco
        from dm_control.suite import finger

        control = env.unwrapped._env
        if not isinstance(control.task, finger.Spin | finger.Turn):
            raise ValueError(f"{env.spec.id if env.spec else env!r} is not a finger task")
        physics = control.physics
        if (
            not physics.legacy_step
            or physics.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
        ):
            raise ValueError("FingerSteps takes dm_control's legacy step of Euler integration")
        self._mujoco = mujoco
        self._control, self._physics = control, physics
        self._model, self._data = physics.model.ptr, physics.data.ptr
        self._turn = isinstance(control.task, finger.Turn)
        self._spin_velocity = finger._SPIN_VELOCITY
        # Views of MjData's and MjModel's arrays, made once (each attribute read makes one).
        self._ctrl, self._sensordata = self._data.ctrl, self._data.sensordata
        self._warnings = self._data.warning.number
        self._warnings_before = np.empty_like(self._warnings)
        self._site_size = self._model.site_size
        self._sub_steps = int(control._n_sub_steps)

        def address(name: str, *entries: int) -> list[int]:
            start = int(physics.model.sensor(name).adr[0])
            return [start + entry for entry in entries or (0,)]

        # One read of every sensor the observation takes: the joint angles, the x and z of
        # the tip, spinner and target frames, the touch sensors and the joint velocities.
        self._sensors = np.array(
            address("proximal")
            + address("distal")
            + address("tip", 0, 2)
            + address("spinner", 0, 2)
            + address("target", 0, 2)
            + address("touchtop")
            + address("touchbottom")
            + address("proximal_velocity")
            + address("distal_velocity")
            + address("hinge_velocity")
        )
        self._target_site = int(physics.model.site("target").id)
        self._keys = list(env.unwrapped.observation_space.spaces)  # FlattenObservation's order
        self._steps = 0

    def started(self) -> None:
        """Count the next step as its episode's first (call after each gymnasium reset)."""
        self._steps = 0

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool]:
        """Take one step; return the flat observation, reward, terminated and truncated.

        :param action: the action, float32 as the gymnasium env is handed it
        :raises dm_control.rl.control.PhysicsError: MuJoCo warned of an invalid state, as
            dm_control raises it
        """
        control, physics, data = self._control, self._physics, self._data
        # dm_control's before_step, then Physics.step's legacy step and its state check.
        np.copyto(self._ctrl, action)
        np.copyto(self._warnings_before, self._warnings)
        self._mujoco.mj_step2(self._model, data)
        if self._sub_steps > 1:
            self._mujoco.mj_step(self._model, data, self._sub_steps - 1)
        self._mujoco.mj_step1(self._model, data)
        if (self._warnings > self._warnings_before).any():
            self._raise_invalid_state()
        if control.task.visualize_reward:
            control.task.after_step(physics)
        read = self._sensordata[self._sensors]
        tip = read[2:4] - read[4:6]
        parts = {
            "position": np.concatenate((read[0:2], tip)),
            "velocity": read[10:13],
            "touch": np.log1p(read[8:10]),
        }
        if self._turn:
            target = read[6:8] - read[4:6]
            distance = np.linalg.norm(target - tip) - self._site_size[self._target_site, 0]
            parts["target_position"], parts["dist_to_target"] = target, np.array([distance])
            reward = float(distance <= 0)
        else:
            reward = float(read[12] <= -self._spin_velocity)
        obs = np.concatenate([parts[key] for key in self._keys])
        self._steps += 1
        # dm_control's time limit (a discount of 1) or the task's termination; shimmy's reading.
        if self._steps >= control._step_limit:
            discount = 1.0
        else:
            discount = control.task.get_termination(physics)
        last = discount is not None
        return obs, reward, last and discount == 0, last and discount > 0

    def _raise_invalid_state(self) -> None:
        from dm_control.rl.control import PhysicsError

        new = self._warnings > self._warnings_before
        names = np.compress(new, list(self._mujoco.mjtWarning.__members__))
        raise PhysicsError(f"Physics state is invalid. Warning(s) raised: {', '.join(names)}")
