"""The exploration box of figures 1 and 32: a point in a square, moved by its actions.

A reward-free probe of how far and how evenly a noise carries an agent before any learning.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from perlin_rl.metrics.smoothness import ActionKind, jerk_order


class ExplorationBox(gym.Env[np.ndarray, np.ndarray]):
    """A point in the square box ``[-half_width, half_width]^2``, its action a velocity.

    **Dynamics.** The action ``a`` in ``[-1, 1]^2`` (clipped there) is, with ``actions_are=
    "velocity"`` (default), the velocity: ``x' = clip(x + max_step * a)``, so one step moves the
    point at most ``max_step`` per axis. With ``actions_are="acceleration"`` it is the change of
    the velocity: ``v' = clip(v + max_step * a, -max_step, max_step)`` then ``x' = clip(x +
    v')``. The clip is to the box: a point pushed into a wall stays on it, and in acceleration
    mode the velocity component into that wall is set to 0 (an inelastic wall).

    **Observation.** The position ``(x, y)``; in acceleration mode ``(x, y, vx, vy)``.

    **Reward, termination.** Reward 0: exploring is the task. Never terminates; registered with
    ``max_episode_steps=1000``. ``info["position"]`` holds the position.

    **Reset.** The point starts at ``start`` (default the centre) at rest;
    ``reset(options={"position": (x, y)})`` starts it elsewhere.

    :param half_width: half the side of the box.
    :param max_step: the largest displacement (velocity mode) or change of velocity
        (acceleration mode) per step and per axis.
    :param actions_are: ``"velocity"`` or ``"acceleration"``.
    :param start: the start position.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(
        self,
        half_width: float = 1.0,
        max_step: float = 0.02,
        actions_are: ActionKind = "velocity",
        start: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        jerk_order(actions_are)  # raises the one error of an unknown action kind
        if half_width <= 0 or max_step <= 0:
            raise ValueError(
                f"half_width={half_width} and max_step={max_step} must both be positive"
            )
        self.half_width = float(half_width)
        self.max_step = float(max_step)
        self.actions_are: ActionKind = actions_are
        self.start = self._checked_position(start)
        self.low = np.full(2, -self.half_width)
        self.high = np.full(2, self.half_width)
        dim = 2 if actions_are == "velocity" else 4
        bound = np.concatenate([self.high, np.full(2, self.max_step)])[:dim]
        self.observation_space = spaces.Box(-bound, bound, dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._position = self.start.copy()
        self._velocity = np.zeros(2)

    def _checked_position(self, position: Any) -> np.ndarray:
        pos = np.asarray(position, dtype=np.float64)
        if pos.shape != (2,) or np.any(np.abs(pos) > self.half_width):
            raise ValueError(
                f"position {position!r} must be two numbers inside the box "
                f"[-{self.half_width}, {self.half_width}]^2"
            )
        return pos.copy()

    def _obs(self) -> np.ndarray:
        if self.actions_are == "velocity":
            return self._position.copy()
        return np.concatenate([self._position, self._velocity])

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Put the point at the start (or at ``options["position"]``) at rest."""
        super().reset(seed=seed)
        start = (options or {}).get("position")
        self._position = self.start.copy() if start is None else self._checked_position(start)
        self._velocity = np.zeros(2)
        return self._obs(), {"position": self._position.copy()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Move the point by one step of its dynamics (see the class docstring)."""
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(2), -1.0, 1.0)
        if self.actions_are == "velocity":
            moved = self._position + self.max_step * a
        else:
            self._velocity = np.clip(
                self._velocity + self.max_step * a, -self.max_step, self.max_step
            )
            moved = self._position + self._velocity
        self._position = np.clip(moved, self.low, self.high)
        if self.actions_are == "acceleration":
            self._velocity[self._position != moved] = 0.0
        return self._obs(), 0.0, False, False, {"position": self._position.copy()}
