"""The protocol every noise process follows, and the input checks they share.

A process hands out one time step of noise of a fixed shape per `sample()`, env axis first.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Iterable
from numbers import Integral, Real
from typing import Any, ClassVar

import numpy as np

from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.perlin import check_seed

# "episode": reset() starts the envs named afresh (a new episode, new randomness).
# "never": the published code's way: the noise is drawn once and runs on across episode ends,
# one step counter for all envs; reset() only checks its indices.
RESTART_MODES = ("episode", "never")
DEFAULT_RESTART = "episode"


def check_restart(restart: object) -> str:
    """Return `restart` if it names a restart mode, else raise ValueError.

    :param restart: the candidate mode
    :return: the mode
    """
    return check_choice("restart", restart, RESTART_MODES)


# 2^27 envs x dims is 1 GiB per float64 array of a step, far beyond any vectorised env.
MAX_SHAPE_VALUES = 2**27


def check_shape(shape: object) -> tuple[int, ...]:
    """Return `shape` as a tuple of positive ints, or raise ValueError.

    :param shape: an int (one env with that many dimensions) or a non-empty tuple of ints
    :return: the shape as a tuple
    """
    dims = (shape,) if isinstance(shape, Integral) else shape
    if (
        not isinstance(dims, tuple | list)
        or len(dims) == 0
        or any(isinstance(d, bool) or not isinstance(d, Integral) or d < 1 for d in dims)
    ):
        raise ValueError(
            f"shape must be a positive int or a non-empty tuple of positive ints, got {shape!r}"
        )
    size = math.prod(int(d) for d in dims)
    if size > MAX_SHAPE_VALUES:
        raise ValueError(
            f"shape {tuple(dims)!r} holds {size:,} values per step; at most "
            f"{MAX_SHAPE_VALUES:,} (2^27: a process keeps several float64 arrays of its shape)"
        )
    return tuple(int(d) for d in dims)


def check_positive(value: object, name: str) -> float:
    """Return `value` as a float if it is finite and > 0, else raise ValueError.

    :param value: the candidate value
    :param name: the parameter name used in the error message
    :return: the value as a float
    """
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    if value <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return float(value)


def check_progress(progress_remaining: object) -> float:
    """Return `progress_remaining` as a float if it is a number in [0, 1], else raise ValueError.

    :param progress_remaining: the share of training still to come (SB3's convention)
    """
    if (
        isinstance(progress_remaining, bool)
        or not isinstance(progress_remaining, Real)
        or not 0.0 <= progress_remaining <= 1.0
    ):
        raise ValueError(
            f"progress_remaining must be a number in [0, 1] (1 at the start of training, 0 at "
            f"its end), got {progress_remaining!r}"
        )
    return float(progress_remaining)


def check_int_at_least(value: object, name: str, minimum: int) -> int:
    """Return `value` as an int if it is an integer >= `minimum`, else raise ValueError.

    :param value: the candidate value
    :param name: the parameter name used in the error message
    :param minimum: the smallest allowed value
    :return: the value as an int
    """
    if isinstance(value, bool) or not isinstance(value, Integral) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


class NoiseProcess(ABC):
    """A seeded stream of noise, one time step of `shape` per `sample()`.

    The first axis of `shape` is the env axis: each env is an independent stream that `reset`
    can restart on its own. A 1-D shape `(action_dim,)` is a single env.

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the process's numpy Generator (None = fresh entropy)
    """

    kind: ClassVar[str]

    def __init__(self, shape: int | tuple[int, ...], seed: int | None = None) -> None:
        self._shape = check_shape(shape)
        self._seed = None if seed is None else check_seed(seed)
        if self._seed is not None and self._seed < 0:
            raise ValueError(f"seed must be None or an integer >= 0, got {seed!r}")
        self._rng = np.random.default_rng(self._seed)
        self._n_envs = self._shape[0] if len(self._shape) > 1 else 1
        self._n_dims = math.prod(self._shape[1:]) if len(self._shape) > 1 else self._shape[0]

    @property
    def shape(self) -> tuple[int, ...]:
        """The shape of every sample, env axis first."""
        return self._shape

    @property
    def n_envs(self) -> int:
        """The number of independent env streams (1 for a 1-D shape)."""
        return self._n_envs

    @property
    @abstractmethod
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""

    @abstractmethod
    def sample(self) -> np.ndarray:
        """Return the next time step of every env.

        :return: float32 array of `shape`; do not write into it
        """

    @abstractmethod
    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Start a new episode for the envs named (all envs if None).

        :param indices: env indices along the first axis, or None for every env
        """

    @property
    def follows_progress(self) -> bool:
        """Whether the process changes with the training's progress (a k_speed schedule)."""
        return False

    def set_progress(self, progress_remaining: float) -> None:
        """Tell the process how much of training is left (SB3's progress_remaining, 1 -> 0).

        A process with a schedule (a Perlin kind's k_speed) takes its new speed from it; the
        others only check the value.

        :param progress_remaining: a number in [0, 1]
        """
        check_progress(progress_remaining)

    @abstractmethod
    def _get_state(self) -> dict[str, Any]:
        """Return the process-specific part of the state (plain numpy/python values)."""

    @abstractmethod
    def _set_state(self, state: dict[str, Any]) -> None:
        """Restore the process-specific part of the state written by `_get_state`."""

    def state_dict(self) -> dict[str, Any]:
        """Return a picklable snapshot from which `load_state_dict` continues identically.

        :return: a dict of plain numpy and python values
        """
        return {
            "kind": self.kind,
            "shape": self._shape,
            "params": self.params,
            "rng": self._rng.bit_generator.state,
            **self._get_state(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Continue from a snapshot of a process of the same kind, shape and params.

        :param state: a dict from `state_dict`
        """
        for field, mine in (("kind", self.kind), ("shape", self._shape), ("params", self.params)):
            theirs = state.get(field)
            if field == "shape" and theirs is not None:
                theirs = tuple(theirs)
            if theirs != mine:
                raise ValueError(
                    f"state_dict has {field} {theirs!r}; this process needs {field} {mine!r}"
                )
        self._rng.bit_generator.state = state["rng"]
        self._set_state(state)

    def _env_indices(self, indices: Iterable[int] | None) -> np.ndarray:
        """Return the envs named by `indices` as a sorted int64 array without repeats."""
        if indices is None:
            return np.arange(self._n_envs)
        if isinstance(indices, Integral | str):
            raise ValueError(
                f"reset indices must be None or an iterable of env indices in "
                f"[0, {self._n_envs - 1}], got {indices!r}"
            )
        raw = list(indices.ravel() if isinstance(indices, np.ndarray) else indices)
        bad = [
            i
            for i in raw
            if isinstance(i, bool | np.bool_)
            or not isinstance(i, Integral)
            or not 0 <= i < self._n_envs
        ]
        if bad:
            raise ValueError(
                f"reset indices must be env indices in [0, {self._n_envs - 1}], got {bad!r}"
            )
        return np.unique(np.asarray(raw, dtype=np.int64))

    def __repr__(self) -> str:
        params = ", ".join(f"{name}={value!r}" for name, value in self.params.items())
        sep = ", " if params else ""
        return f"{type(self).__name__}(kind={self.kind!r}, shape={self._shape}{sep}{params})"
