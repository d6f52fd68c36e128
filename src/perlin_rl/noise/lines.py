"""2-D Perlin noise along the sampling lines of the Perlin process, computed per lattice column.

Dimension i of an env samples Perlin(t * k_speed, y_i), y_i = 2 i + frac(k_offset) (section 3.1).
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np

from perlin_rl.noise.fields import PAPER_FIELD, fade_of, gradients_2d, lattice_keys_2d

# Dimension i uses lattice rows 2i and 2i + 1 only, so no two dimensions share a gradient.
ROW_STRIDE = 2


def line_fraction(k_offset: float) -> float:
    """Return the fractional y offset shared by every sampling line, or raise ValueError.

    Only frac(k_offset) matters: it sets the marginal law along the line (std about 0.17 at
    0, 0.25 at 0.5). An integer offset puts the lines on lattice rows, which the paper avoids.

    :param k_offset: the offset parameter of the process
    :return: frac(k_offset) in (0, 1)
    """
    if isinstance(k_offset, bool) or not isinstance(k_offset, Real) or not math.isfinite(k_offset):
        raise ValueError(f"k_offset must be a finite number, got {k_offset!r}")
    fraction = float(k_offset) - math.floor(k_offset)
    if fraction == 0.0:
        raise ValueError(
            f"k_offset must not be an integer (got {k_offset!r}): the sampling lines would run "
            "along lattice rows; use a non-integer such as pi"
        )
    return fraction


def line_points(steps: np.ndarray, k_speed: float, y_frac: float, n_dims: int) -> np.ndarray:
    """Return the 2-D points (t * k_speed, y_i) that the lines sample, for checks and plots.

    :param steps: int array of time steps, any shape
    :param k_speed: step length along x
    :param y_frac: fractional offset of the lines
    :param n_dims: number of dimensions (lines)
    :return: float64 array (*steps.shape, n_dims, 2)
    """
    x = np.broadcast_to((steps * k_speed)[..., None], (*steps.shape, n_dims))
    y = np.broadcast_to(ROW_STRIDE * np.arange(n_dims) + y_frac, x.shape)
    return np.stack([x, y], axis=-1)


def line_values(
    seeds: np.ndarray,
    start: np.ndarray,
    n_steps: int,
    k_speed: float,
    y_frac: float,
    n_dims: int,
    field: str = PAPER_FIELD,
    origin: np.ndarray | None = None,
) -> np.ndarray:
    """Evaluate raw 2-D Perlin noise on the sampling lines for a block of steps of many envs.

    Step t of env e is at x = origin_e + t * k_speed along its lines (x = t * k_speed without
    an origin: a scheduled speed's steps count from its last change, the origin holds the
    running sum of the speeds before it).

    Along a line the two lattice rows of a column combine into one linear function
    p_j (x - j) + q_j, so gradients are hashed once per lattice column and not per step. For
    the paper's field the result equals `perlin(line_points(...), seed)` up to float32
    rounding; the package's field has the same form with its own fade and gradients. The work
    per step does not grow with k_speed: when steps skip columns (k_speed above 2), only the
    two columns of each step's cell are hashed, not every column the block spans.

    :param seeds: uint64 array (m,), the Perlin seed of each env
    :param start: int64 array (m,), the first time step of each env
    :param n_steps: number of consecutive steps
    :param k_speed: step length along x (> 0)
    :param y_frac: fractional offset of the lines
    :param n_dims: number of dimensions (lines) per env
    :param field: the Perlin field, one of `perlin_rl.noise.fields.FIELDS`
    :param origin: float64 array (m,), the position of each env's step 0, or None for 0
    :return: float32 array (n_steps, m, n_dims)
    """
    fade = fade_of(field)
    m = seeds.shape[0]
    steps = start[None, :] + np.arange(n_steps)[:, None]
    x = steps * k_speed
    if origin is not None:
        x = origin[None, :] + x
    column = np.floor(x)
    fx = (x - column).astype(np.float32)
    column = column.astype(np.int64)
    first = column[0]
    n_cols = int((column[-1] - first).max()) + 2

    if n_cols <= 2 * n_steps:
        # Steps fill the columns they span: hash each column once and gather cells.
        pairs = _column_lines(seeds, first[:, None] + np.arange(n_cols), y_frac, n_dims, field)
        # cells[e, j] = (p_j, q_j, p_{j+1}, q_{j+1}) for the cell [j, j + 1] of env e.
        cells = np.concatenate([pairs[:, :-1], pairs[:, 1:]], axis=2)
        # One flat row index per (step, env): np.take copies contiguous rows, faster than 2-D
        # fancy indexing.
        row = column - first[None, :] + (np.arange(m) * (n_cols - 1))[None, :]
        gathered = np.take(cells.reshape(m * (n_cols - 1), 4, n_dims), row, axis=0)
    else:
        # Steps skip columns: hash only both ends of each step's cell (env-major, as hashed).
        lower = _column_lines(seeds, column.T, y_frac, n_dims, field)
        upper = _column_lines(seeds, column.T + 1, y_frac, n_dims, field)
        gathered = np.concatenate([lower, upper], axis=2).transpose(1, 0, 2, 3)
    w = fade(fx)
    coef = np.stack([(1 - w) * fx, 1 - w, w * (fx - 1), w], axis=-1)
    return np.einsum("smk,smkd->smd", coef, gathered)


def _column_lines(
    seeds: np.ndarray, columns: np.ndarray, y_frac: float, n_dims: int, field: str
) -> np.ndarray:
    # (p_j, q_j) of each env's columns j (m, k) on every line: float32 (m, k, 2, n_dims). The
    # lines' noise in the cell [j, j + 1] is p_j (x - j) + q_j blended with column j + 1's.
    rows = ROW_STRIDE * np.arange(n_dims)
    grad_lo = gradients_2d(lattice_keys_2d(seeds, columns, rows, field), field)
    grad_hi = gradients_2d(lattice_keys_2d(seeds, columns, rows + 1, field), field)
    sy = np.float32(fade_of(field)(y_frac))
    fy = np.float32(y_frac)
    slope = (1 - sy) * grad_lo[..., 0] + sy * grad_hi[..., 0]
    intercept = ((1 - sy) * fy) * grad_lo[..., 1] + (sy * (fy - 1)) * grad_hi[..., 1]
    return np.stack([slope, intercept], axis=2)
