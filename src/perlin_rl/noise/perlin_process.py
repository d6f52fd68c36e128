"""The Perlin noise process of section 3.1: smooth, temporally correlated N(0, 1) exploration.

eps[e, i] at step t of env e is Normalize(Perlin2D(x_t, y_i)) with the env's episode seed and
x_t = t * k_speed (the running sum of the speeds under a k_speed schedule).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from perlin_rl.noise.base import DEFAULT_RESTART, check_progress, check_restart
from perlin_rl.noise.block import BlockNoise
from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.fields import PAPER_FIELD, check_field
from perlin_rl.noise.lines import line_fraction, line_values
from perlin_rl.noise.normalize import NORMALIZE_METHODS, Normalizer, get_normalizer
from perlin_rl.noise.schedules import (
    DEFAULT_K_SPEED,
    KSpeedLike,
    KSpeedSchedule,
    as_k_speed,
    check_k_speed,
    check_scaled_k_speed,
    saved_k_speed,
)

DEFAULT_K_OFFSET = math.pi
DEFAULT_NORMALIZE = "poly"
# "per_env": each env reads its own field (its episode seed). "shared": the published code's
# way, every env reads further lines of env 0's field, env e's dimension i on line
# e * n_dims + i; on the package field these are copies of each other 20 columns apart.
LINE_MODES = ("per_env", "shared")
DEFAULT_LINES = "per_env"


def check_normalize(normalize: object) -> str:
    """Return `normalize` if it names a normaliser, else raise ValueError.

    :param normalize: the candidate method name
    :return: the method name
    """
    return check_choice("normalize", normalize, NORMALIZE_METHODS)


def check_lines(lines: object, restart: str) -> str:
    """Return `lines` if it names a line mode that works with `restart`, else raise ValueError.

    :param lines: the candidate line mode
    :param restart: the process's (checked) restart mode
    :return: the line mode
    """
    check_choice("lines", lines, LINE_MODES)
    if lines == "shared" and restart != "never":
        raise ValueError(
            f"lines='shared' needs restart='never', got restart={restart!r}: a reset of one "
            "env cannot redraw the field every env reads; choose one of: never"
        )
    return str(lines)


class PerlinLineNoise(BlockNoise):
    """What every Perlin kind shares: its sampling lines, field, normaliser and restarts.

    Subclasses call `__init__` with their number of episode seeds, then `_start()`, and build
    their values from `_line`. `params` holds k_speed, k_offset and normalize always, and
    field, restart and lines only when they differ from their defaults, so snapshots and
    configs made before these options existed stay valid.

    A k_speed schedule (`perlin_rl.noise.schedules`) sets the speed at each `set_progress`;
    each env's position on its lines is the running sum of its speeds since its episode
    began: origin + (t - t0) * k, where a change of speed at step t0 adds the steps at the old
    speed to the origin. A constant speed keeps origin 0 and t0 0, the positions t * k_speed,
    bit for bit. The normaliser does not depend on k_speed (it is fitted on evenly visited
    cell positions, `perlin_rl.noise.normalize`), so it serves every speed of a schedule.

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator that draws episode seeds (None = fresh entropy)
    :param n_seeds: the number of episode seeds of each env
    :param k_speed: step length along the line (> 0, not an integer), or a schedule of it
        (``"lin_<start>_<end>"``, a callable of progress_remaining); the smoothness knob
    :param k_offset: sets the fractional offset of the lines (only frac(k_offset) matters)
    :param normalize: "poly", "quantile" or "constant"
    :param field: "paper" or "perlin-noise"
    :param restart: "episode" or "never"
    :param lines: "per_env" or "shared" (needs restart "never": one env's reset cannot
        redraw a field the others read)
    """

    def __init__(
        self,
        shape: int | tuple[int, ...],
        seed: int | None,
        n_seeds: int,
        k_speed: KSpeedLike,
        k_offset: float,
        normalize: str,
        field: str,
        restart: str,
        lines: str,
    ) -> None:
        super().__init__(shape, seed, n_seeds=n_seeds)
        speed = as_k_speed(k_speed)
        for name, scale in self._speed_scales().items():
            check_scaled_k_speed(speed, scale, name)
        self._schedule = speed if isinstance(speed, KSpeedSchedule) else None
        self._k_speed = speed if self._schedule is None else self._schedule.value(1.0)
        self._progress = 1.0
        # Per env: the position of the step `_origin_step`, where the current speed began.
        self._origin = np.zeros(self._n_envs, dtype=np.float64)
        self._origin_step = np.zeros(self._n_envs, dtype=np.int64)
        self._y_frac = line_fraction(k_offset)
        self._k_offset = float(k_offset)
        self._normalize = check_normalize(normalize)
        self._field = check_field(field)
        self._restart = check_restart(restart)
        self._lines = check_lines(lines, self._restart)
        self._normalizer: Normalizer = get_normalizer(self._normalize, self._y_frac, self._field)

    def _speed_scales(self) -> dict[str, float]:
        """Return the factors of k_speed the process reads its lines at, by their check's name."""
        return {"k_speed": 1.0}

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""
        params: dict[str, Any] = {
            "k_speed": self._k_speed if self._schedule is None else saved_k_speed(self._schedule),
            "k_offset": self._k_offset,
            "normalize": self._normalize,
        }
        if self._field != PAPER_FIELD:
            params["field"] = self._field
        if self._restart != DEFAULT_RESTART:
            params["restart"] = self._restart
        if self._lines != DEFAULT_LINES:
            params["lines"] = self._lines
        return params

    @property
    def k_speed(self) -> float:
        """The current speed: the constant one, or the schedule's at the last progress."""
        return self._k_speed

    @property
    def follows_progress(self) -> bool:
        """Whether k_speed is a schedule."""
        return self._schedule is not None

    def set_progress(self, progress_remaining: float) -> None:
        """Take the schedule's speed at `progress_remaining` from each env's next step on.

        The envs' positions so far stay: the steps at the old speed go into their origins, so
        the noise goes on from where it is, only faster or slower. Without a schedule it only
        checks the value.

        :param progress_remaining: a number in [0, 1] (1 at the start of training)
        """
        progress = check_progress(progress_remaining)
        if self._schedule is None:
            return
        speed = self._schedule.value(progress)
        for name, scale in self._speed_scales().items():
            check_k_speed(speed * scale, f"{name} at progress_remaining {progress:g}")
        self._progress = progress
        if speed == self._k_speed:
            return
        steps = self._next_steps()
        since = steps - self._origin_step
        self._origin += since * self._k_speed
        self._origin_step = steps
        self._k_speed = speed
        # The next change likely comes as many steps later as this one (SAC's changes come
        # every few steps, PPO's every rollout): compute about that many.
        self._refill(int(since.max()))

    def _line(
        self, seeds: np.ndarray, start: np.ndarray, n_steps: int, envs: np.ndarray, scale: int = 1
    ) -> np.ndarray:
        """Return the normalised field on the sampling lines at speed `scale` * k_speed.

        :param seeds: uint64 array (m,), one Perlin seed per env
        :param start: int64 array (m,) of first steps
        :param n_steps: the number of steps
        :param envs: int64 array (m,), the envs of the rows
        :param scale: a power of two the positions are multiplied by (a harmonic octave's)
        :return: float32 array (n_steps, m, n_dims)
        """
        k_speed = self._k_speed * scale
        origin = None
        if self._schedule is not None:
            # Exact: scaling by a power of two commutes with the rounding of each term.
            start = start - self._origin_step[envs]
            origin = self._origin[envs] * scale
        if self._lines == "shared":
            # Only whole blocks of every env are computed here: resets never happen.
            n_lines = seeds.shape[0] * self._n_dims
            raw = line_values(
                seeds[:1],
                start[:1],
                n_steps,
                k_speed,
                self._y_frac,
                n_lines,
                self._field,
                None if origin is None else origin[:1],
            ).reshape(n_steps, seeds.shape[0], self._n_dims)
        else:
            raw = line_values(
                seeds, start, n_steps, k_speed, self._y_frac, self._n_dims, self._field, origin
            )
        return self._normalizer(raw)

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Restart the envs named with fresh episode seeds, unless restart is "never".

        A restarted env's position starts at 0 again, at the current speed.

        :param indices: env indices along the first axis, or None for every env
        """
        if self._restart == "never":
            self._env_indices(indices)
            return
        envs = self._env_indices(indices)
        self._origin[envs] = 0.0
        self._origin_step[envs] = 0
        super().reset(envs)

    def _get_state(self) -> dict[str, Any]:
        state = super()._get_state()
        if self._schedule is not None:
            state.update(
                progress=np.array([self._progress]),
                origin=self._origin.copy(),
                origin_step=self._origin_step.copy(),
            )
        return state

    def _set_state(self, state: dict[str, Any]) -> None:
        if self._schedule is not None:
            progress = np.asarray(state["progress"], dtype=np.float64)
            origin = np.asarray(state["origin"], dtype=np.float64)
            origin_step = np.asarray(state["origin_step"], dtype=np.int64)
            n = (self._n_envs,)
            if progress.shape != (1,) or origin.shape != n or origin_step.shape != n:
                raise ValueError(
                    f"state_dict has progress, origin and origin_step of shapes "
                    f"{progress.shape}, {origin.shape}, {origin_step.shape}; this process "
                    f"needs (1,), {n}, {n}"
                )
            self._progress = check_progress(float(progress[0]))
            self._k_speed = self._schedule.value(self._progress)
            self._origin, self._origin_step = origin.copy(), origin_step.copy()
        super()._set_state(state)


class PerlinNoise(PerlinLineNoise):
    """Perlin noise sampled along one line per action dimension, normalised to N(0, 1).

    Dimension i reads the line y_i = 2 i + frac(k_offset): every line has the same fractional
    offset, hence the same marginal law, and uses its own two lattice rows, hence dimensions
    are independent (on the paper's field). Each env draws its own Perlin seed at every reset
    and restarts at t = 0 (unless restart is "never").

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator that draws episode seeds (None = fresh entropy)
    :param k_speed: step length along the line (> 0, not an integer); the smoothness knob:
        lower is smoother, about 1 / k_speed steps per lattice cell (`k_speed_for` gives the
        speed of a correlation time). The paper uses 0.33. Or a schedule over training:
        ``"lin_<start>_<end>"`` (e.g. ``"lin_0.05_0.33"``, slow to fast) or a callable of
        progress_remaining (1 -> 0), followed at each `set_progress`.
    :param k_offset: sets the fractional offset of the lines; only frac(k_offset) matters and
        must not be 0. The shipped normalisers are for the default pi; other offsets get a
        normaliser fitted on first use (about a second).
    :param normalize: "poly" (the paper's first-order polynomial: exact unit variance),
        "quantile" (the exact map to N(0, 1), KS distance < 0.01) or "constant" (the published
        code's division by pi/20: variance 0.97 on the package's field, 1.40 on the paper's)
    :param field: "paper" (section 2.2: smoothstep, unit gradients) or "perlin-noise" (the
        field of the `perlin-noise` package the published code uses: quintic fade, gradient
        components uniform in [-1, 1], its lattice index x + 10 y + 1; lag-1 0.50 against
        0.56 at k_speed 0.33, and dimension i + 1 repeats dimension i 20 / k_speed steps later)
    :param restart: "episode" (a reset starts the env afresh at t = 0 with a new seed) or
        "never" (the published code: seeds drawn once, one step counter for every env that
        runs on across episode ends)
    :param lines: "per_env" (each env its own field) or "shared" (the published code: env e's
        dimension i reads line e * n_dims + i of env 0's field; needs restart "never")
    """

    kind = "perlin"

    def __init__(
        self,
        shape: int | tuple[int, ...],
        seed: int | None = None,
        k_speed: KSpeedLike = DEFAULT_K_SPEED,
        k_offset: float = DEFAULT_K_OFFSET,
        normalize: str = DEFAULT_NORMALIZE,
        field: str = PAPER_FIELD,
        restart: str = DEFAULT_RESTART,
        lines: str = DEFAULT_LINES,
    ) -> None:
        super().__init__(shape, seed, 1, k_speed, k_offset, normalize, field, restart, lines)
        self._start()

    def _values(
        self, seeds: np.ndarray, start: np.ndarray, n_steps: int, envs: np.ndarray
    ) -> np.ndarray:
        return self._line(seeds[:, 0], start, n_steps, envs)
