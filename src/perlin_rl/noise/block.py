"""A noise process whose value is a pure function of (episode seeds, step), served from blocks.

The Perlin kinds compute many future steps of every env in one vectorised call; `sample()`
only hands out the next row, so its cost is an index and a counter.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Iterable
from typing import Any

import numpy as np

from perlin_rl.noise.base import NoiseProcess

# A block holds about this many values: large enough to amortise numpy's per-call overhead,
# small enough to stay in cache.
_BLOCK_VALUES = 2**16
_MIN_BLOCK_STEPS = 8
_MAX_BLOCK_STEPS = 4096


class BlockNoise(NoiseProcess):
    """Noise given by `_values(seeds, start, n_steps, envs)`, precomputed a block at a time.

    Each env draws `n_seeds` uint64 episode seeds from the process's Generator at every reset;
    its value at step t depends only on those seeds and t, so a state of (Generator, seeds,
    next step per env) continues identically.

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator (None = fresh entropy)
    :param n_seeds: the number of episode seeds of each env
    """

    def __init__(
        self, shape: int | tuple[int, ...], seed: int | None = None, n_seeds: int = 1
    ) -> None:
        super().__init__(shape, seed)
        self._n_seeds = n_seeds
        self._block_steps = int(
            np.clip(
                _BLOCK_VALUES // (self._n_envs * self._n_dims), _MIN_BLOCK_STEPS, _MAX_BLOCK_STEPS
            )
        )
        self._episode_seeds = np.zeros((self._n_envs, self._n_seeds), dtype=np.uint64)
        self._block_start = np.zeros(self._n_envs, dtype=np.int64)
        self._cursor = 0
        self._block_len = 0
        self._block = np.empty((0, self._n_envs, self._n_dims), dtype=np.float32)
        self._rows = self._block.reshape((0, *self._shape))

    @property
    def block_steps(self) -> int:
        """The number of steps computed at once (about 65536 values, 8 to 4096 steps)."""
        return self._block_steps

    def _start(self) -> None:
        """Draw the first episode seeds and compute the first block; subclasses call it last."""
        self._episode_seeds = self._draw_seeds(self._n_envs)
        self._fill(np.zeros(self._n_envs, dtype=np.int64))

    @abstractmethod
    def _values(
        self, seeds: np.ndarray, start: np.ndarray, n_steps: int, envs: np.ndarray
    ) -> np.ndarray:
        """Return the noise of consecutive steps for some envs.

        :param seeds: uint64 array (m, n_seeds) of episode seeds
        :param start: int64 array (m,) of first steps
        :param n_steps: the number of steps
        :param envs: int64 array (m,), the envs the rows are of
        :return: float32 array (n_steps, m, n_dims)
        """

    def _draw_seeds(self, n: int) -> np.ndarray:
        return self._rng.integers(0, 2**64, size=(n, self._n_seeds), dtype=np.uint64)

    def _fill(self, next_steps: np.ndarray, n_steps: int | None = None) -> None:
        # A new array each time: rows already handed out stay valid for the caller.
        self._block_len = self._block_steps if n_steps is None else n_steps
        block = self._values(
            self._episode_seeds, next_steps, self._block_len, np.arange(self._n_envs)
        )
        # Contiguous, so that `_rows` is a view and a reset's writes reach it.
        self._block = np.ascontiguousarray(block)
        self._rows = self._block.reshape((self._block_len, *self._shape))
        self._block_start = next_steps
        self._cursor = 0

    def sample(self) -> np.ndarray:
        """Return the next step of every env: a view of a block row the process never reuses.

        :return: float32 array of `shape`
        """
        if self._cursor == self._block_len:
            self._fill(self._block_start + self._block_len)
        row = self._rows[self._cursor]
        self._cursor += 1
        return row

    def _next_steps(self) -> np.ndarray:
        """Return the next step of every env, int64 (n_envs,)."""
        return self._block_start + self._cursor

    def _refill(self, n_steps: int) -> None:
        """Recompute the block from every env's next step, after a change of the values' law.

        :param n_steps: the steps of the new block (clipped to [8, `block_steps`]): about the
            steps until the next change, so that frequent changes stay cheap
        """
        self._fill(self._next_steps(), int(np.clip(n_steps, _MIN_BLOCK_STEPS, self._block_steps)))

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Restart the envs named at step 0 with fresh episode seeds; the others are untouched.

        :param indices: env indices along the first axis, or None for every env
        """
        envs = self._env_indices(indices)
        if envs.size == 0:
            return
        self._episode_seeds[envs] = self._draw_seeds(envs.size)
        self._block_start[envs] = -self._cursor
        remaining = self._block_len - self._cursor
        if remaining:
            self._block[self._cursor :, envs] = self._values(
                self._episode_seeds[envs], np.zeros(envs.size, dtype=np.int64), remaining, envs
            )

    def _get_state(self) -> dict[str, Any]:
        return {
            "episode_seeds": self._episode_seeds.copy(),
            "steps": self._next_steps(),
        }

    def _set_state(self, state: dict[str, Any]) -> None:
        seeds = np.asarray(state["episode_seeds"], dtype=np.uint64)
        steps = np.asarray(state["steps"], dtype=np.int64)
        if seeds.shape != self._episode_seeds.shape or steps.shape != (self._n_envs,):
            raise ValueError(
                f"state_dict has episode seeds of shape {seeds.shape} and steps of shape "
                f"{steps.shape}; this process needs {self._episode_seeds.shape} and "
                f"({self._n_envs},)"
            )
        self._episode_seeds = seeds.copy()
        self._fill(steps.copy())
