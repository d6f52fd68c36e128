"""Smoothness of action sequences: the mean squared jerk of appendix B.1, batch and streaming.

Lower is smoother; white noise of unit variance scores 2 as accelerations.
"""

from __future__ import annotations

from typing import Literal, get_args

import numpy as np

ActionKind = Literal["acceleration", "velocity"]
"""What an env's actions set: forces and torques are accelerations, position steps velocities."""
ACTION_KINDS: tuple[str, ...] = get_args(ActionKind)
# Finite differences from an action to its jerk: one of accelerations, two of velocities.
_DIFFERENCES = {"acceleration": 1, "velocity": 2}


def jerk_order(actions_are: str) -> int:
    """Return how many finite differences turn actions of that kind into jerks.

    :param actions_are: "acceleration" or "velocity"
    :return: 1 for accelerations, 2 for velocities
    :raises ValueError: naming the bad kind and the allowed ones
    """
    if actions_are not in _DIFFERENCES:
        raise ValueError(
            f"unknown actions_are {actions_are!r}; choose one of: {', '.join(ACTION_KINDS)}"
        )
    return _DIFFERENCES[actions_are]


def mean_squared_jerk(
    actions: np.ndarray, dt: float = 1.0, actions_are: str = "acceleration"
) -> float:
    """Return the mean squared jerk of a trajectory of actions (appendix B.1).

    Jerk is one finite difference of accelerations, j_t = (a_t - a_{t-1}) / dt, or two of
    velocities (a_t = (v_{t+1} - v_t) / dt, then j_t = (a_{t+1} - a_t) / dt). The squared
    jerk is averaged over time and every other axis (envs, action dimensions).

    :param actions: array (T, ...) with time on axis 0; T >= 2 for accelerations, >= 3 for
        velocities
    :param dt: the time step (> 0)
    :param actions_are: "acceleration" or "velocity"
    :return: the mean squared jerk
    """
    n_diffs = jerk_order(actions_are)
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
    x = np.asarray(actions, dtype=np.float64)
    if x.ndim == 0 or x.shape[0] < n_diffs + 1:
        raise ValueError(
            f"actions must have at least {n_diffs + 1} steps on axis 0 when they are "
            f"{actions_are}s, got shape {x.shape}"
        )
    jerk = np.diff(x, n=n_diffs, axis=0) / dt**n_diffs
    return float(np.mean(jerk**2))


class JerkMeter:
    """Mean squared jerk of the actions of several envs, fed one step at a time.

    Jerks are never taken across an episode boundary. The squared jerk is averaged over action
    dimensions, pooled over the steps of each env, then averaged over envs: on one episode of
    one env it equals ``mean_squared_jerk`` (dt = 1 step). It keeps only the last action (and,
    for velocities, the last difference), so a step costs O(n_envs * action_dim).

    :param n_envs: number of envs
    :param actions_are: "acceleration" (one difference) or "velocity" (two)
    """

    def __init__(self, n_envs: int, actions_are: str = "acceleration") -> None:
        self.n_envs = n_envs
        self.order = jerk_order(actions_are)
        self._last: np.ndarray | None = None
        self._last_diff: np.ndarray | None = None
        # Steps of the current episode of each env seen so far.
        self._length = np.zeros(n_envs, dtype=np.int64)
        self._sum = np.zeros(n_envs)
        self._count = np.zeros(n_envs, dtype=np.int64)
        self._dims = 1

    def update(
        self, actions: np.ndarray, dones: np.ndarray, active: np.ndarray | None = None
    ) -> None:
        """Add one step's executed actions.

        :param actions: shape (n_envs, ...)
        :param dones: shape (n_envs,), True where the step ended the episode
        :param active: shape (n_envs,), False for envs whose steps must not count
        """
        current = np.asarray(actions, dtype=np.float64).reshape(self.n_envs, -1)
        self._dims = current.shape[1]
        self._length += 1
        if self._last is not None:
            diff = current - self._last
            jerk = diff if self.order == 1 else None
            if self.order == 2 and self._last_diff is not None:
                jerk = diff - self._last_diff
            self._last_diff = diff
            if jerk is not None:
                valid = self._length > self.order
                if active is not None:
                    valid &= np.asarray(active, dtype=bool)
                # Summed over dimensions here, divided by their number in value(): fewer ops.
                self._sum += np.einsum("ij,ij->i", jerk, jerk) * valid
                self._count += valid
        self._last = current
        self._length[np.asarray(dones, dtype=bool).reshape(self.n_envs)] = 0

    def clear(self) -> None:
        """Forget the jerks so far; episodes in progress keep counting their steps."""
        self._sum[:] = 0.0
        self._count[:] = 0

    def per_env(self) -> np.ndarray:
        """Return each env's MSJ since the last ``clear``, NaN for an env without a jerk yet."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(
                self._count > 0, self._sum / (self._dims * np.maximum(self._count, 1)), np.nan
            )

    def value(self) -> float | None:
        """Return the MSJ averaged over envs that have a jerk, None if none has."""
        per_env = self.per_env()
        finite = np.isfinite(per_env)
        return float(per_env[finite].mean()) if finite.any() else None
