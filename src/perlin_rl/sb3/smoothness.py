"""Mean squared jerk of the executed actions, accumulated step by step while an agent trains.

Vectorised over envs; a jerk is never taken across an episode boundary.
"""

from __future__ import annotations

import numpy as np


class RunningJerk:
    """Per-env mean squared jerk of acceleration-like actions, one step at a time.

    The jerk of a step is ``a_t - a_{t-1}`` (appendix B.1 for actions that are accelerations,
    ``dt = 1`` step), averaged over action dimensions and squared-then-pooled over every pair of
    consecutive steps of the same episode, as ``perlin_rl.metrics.mean_squared_jerk`` does on
    one episode. Storing only the previous action keeps it O(n_envs * action_dim) per step.

    :param n_envs: number of envs of the VecEnv
    """

    def __init__(self, n_envs: int) -> None:
        self.n_envs = n_envs
        self._previous: np.ndarray | None = None
        self._continues = np.zeros(n_envs, dtype=bool)
        self._sum = np.zeros(n_envs)
        self._count = np.zeros(n_envs, dtype=np.int64)

    def update(self, actions: np.ndarray, dones: np.ndarray) -> None:
        """Add the actions executed in one step and which envs ended their episode with it.

        :param actions: executed actions, shape ``(n_envs, ...)``
        :param dones: shape ``(n_envs,)``, True where the step ended the episode
        """
        current = np.array(actions, dtype=np.float64).reshape(self.n_envs, -1)
        if self._previous is not None:
            jerk = current - self._previous
            # Summed over dimensions here, divided by their number in per_env: fewer ops a step.
            self._sum += np.einsum("ij,ij->i", jerk, jerk) * self._continues
            self._count += self._continues
        self._previous = current
        self._continues = ~np.asarray(dones, dtype=bool).reshape(self.n_envs)

    def clear(self) -> None:
        """Forget the accumulated jerks; the last action stays, so the next step still counts."""
        self._sum[:] = 0.0
        self._count[:] = 0

    def per_env(self) -> np.ndarray:
        """Return each env's MSJ since the last ``clear``, NaN for an env without a jerk yet."""
        dims = 1 if self._previous is None else self._previous.shape[1]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(
                self._count > 0, self._sum / (dims * np.maximum(self._count, 1)), np.nan
            )

    def value(self) -> float | None:
        """Return the mean over envs of their MSJ, or None if no env has a jerk yet."""
        per_env = self.per_env()
        finite = np.isfinite(per_env)
        return float(per_env[finite].mean()) if finite.any() else None
