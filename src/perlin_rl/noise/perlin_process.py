"""The Perlin noise process of section 3.1: smooth, temporally correlated N(0, 1) exploration.

eps[e, i] at step t of env e is Normalize(Perlin2D(t * k_speed, y_i)) with the env's episode seed.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from perlin_rl.noise.base import DEFAULT_RESTART, check_positive, check_restart
from perlin_rl.noise.block import BlockNoise
from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.fields import PAPER_FIELD, check_field
from perlin_rl.noise.lines import line_fraction, line_values
from perlin_rl.noise.normalize import NORMALIZE_METHODS, Normalizer, get_normalizer

# The paper's k_speed (appendix C): about three steps per lattice cell.
DEFAULT_K_SPEED = 0.33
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


def check_k_speed(k_speed: object, name: str = "k_speed") -> float:
    """Return `k_speed` as a float if it is finite, > 0 and not an integer, else raise.

    An integer step lands every sample on a lattice column, where the marginal law differs
    (std 0.54 after the normaliser) and consecutive samples are independent.

    :param k_speed: the candidate step length along the sampling lines
    :param name: the parameter name used in the error message
    :return: the step length
    """
    speed = check_positive(k_speed, name)
    if speed.is_integer():
        raise ValueError(
            f"{name} must not be an integer, got {k_speed!r}: every step would land on a "
            f"lattice column; use a value such as {DEFAULT_K_SPEED}"
        )
    return speed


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

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator that draws episode seeds (None = fresh entropy)
    :param n_seeds: the number of episode seeds of each env
    :param k_speed: step length along the line (> 0, not an integer); the smoothness knob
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
        k_speed: float,
        k_offset: float,
        normalize: str,
        field: str,
        restart: str,
        lines: str,
    ) -> None:
        super().__init__(shape, seed, n_seeds=n_seeds)
        self._k_speed = check_k_speed(k_speed)
        self._y_frac = line_fraction(k_offset)
        self._k_offset = float(k_offset)
        self._normalize = check_normalize(normalize)
        self._field = check_field(field)
        self._restart = check_restart(restart)
        self._lines = check_lines(lines, self._restart)
        self._normalizer: Normalizer = get_normalizer(self._normalize, self._y_frac, self._field)

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this process with `make_noise`."""
        params: dict[str, Any] = {
            "k_speed": self._k_speed,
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

    def _line(
        self, seeds: np.ndarray, start: np.ndarray, n_steps: int, k_speed: float
    ) -> np.ndarray:
        """Return the normalised field on the sampling lines at speed `k_speed`.

        :param seeds: uint64 array (m,), one Perlin seed per env
        :param start: int64 array (m,) of first steps
        :param n_steps: the number of steps
        :param k_speed: the step length along the lines
        :return: float32 array (n_steps, m, n_dims)
        """
        if self._lines == "shared":
            # Only whole blocks of every env are computed here: resets never happen.
            n_lines = seeds.shape[0] * self._n_dims
            raw = line_values(
                seeds[:1], start[:1], n_steps, k_speed, self._y_frac, n_lines, self._field
            ).reshape(n_steps, seeds.shape[0], self._n_dims)
        else:
            raw = line_values(
                seeds, start, n_steps, k_speed, self._y_frac, self._n_dims, self._field
            )
        return self._normalizer(raw)

    def reset(self, indices: Iterable[int] | None = None) -> None:
        """Restart the envs named with fresh episode seeds, unless restart is "never".

        :param indices: env indices along the first axis, or None for every env
        """
        if self._restart == "never":
            self._env_indices(indices)
            return
        super().reset(indices)


class PerlinNoise(PerlinLineNoise):
    """Perlin noise sampled along one line per action dimension, normalised to N(0, 1).

    Dimension i reads the line y_i = 2 i + frac(k_offset): every line has the same fractional
    offset, hence the same marginal law, and uses its own two lattice rows, hence dimensions
    are independent (on the paper's field). Each env draws its own Perlin seed at every reset
    and restarts at t = 0 (unless restart is "never").

    :param shape: an int or a tuple of positive ints, env axis first
    :param seed: seed of the numpy Generator that draws episode seeds (None = fresh entropy)
    :param k_speed: step length along the line (> 0, not an integer); the smoothness knob:
        lower is smoother, about 1 / k_speed steps per lattice cell. The paper uses 0.33.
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
        k_speed: float = DEFAULT_K_SPEED,
        k_offset: float = DEFAULT_K_OFFSET,
        normalize: str = DEFAULT_NORMALIZE,
        field: str = PAPER_FIELD,
        restart: str = DEFAULT_RESTART,
        lines: str = DEFAULT_LINES,
    ) -> None:
        super().__init__(shape, seed, 1, k_speed, k_offset, normalize, field, restart, lines)
        self._start()

    def _values(self, seeds: np.ndarray, start: np.ndarray, n_steps: int) -> np.ndarray:
        return self._line(seeds[:, 0], start, n_steps, self._k_speed)
