"""Smoothness of action sequences: the mean squared jerk of appendix B.1.

Lower is smoother; white noise of unit variance scores 2 as accelerations.
"""

from __future__ import annotations

import numpy as np

ACTION_KINDS = ("acceleration", "velocity")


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
    if actions_are not in ACTION_KINDS:
        raise ValueError(
            f"unknown actions_are {actions_are!r}; choose one of: {', '.join(ACTION_KINDS)}"
        )
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
    x = np.asarray(actions, dtype=np.float64)
    n_diffs = 1 if actions_are == "acceleration" else 2
    if x.ndim == 0 or x.shape[0] < n_diffs + 1:
        raise ValueError(
            f"actions must have at least {n_diffs + 1} steps on axis 0 when they are "
            f"{actions_are}s, got shape {x.shape}"
        )
    jerk = np.diff(x, n=n_diffs, axis=0) / dt**n_diffs
    return float(np.mean(jerk**2))
