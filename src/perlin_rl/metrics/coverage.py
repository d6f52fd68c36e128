"""State-space coverage of a trajectory: the fraction of grid cells of a box it visits.

Measures how far noise-driven exploration spreads (the exploration box of figure 1).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def coverage(
    positions: np.ndarray,
    low: float | Sequence[float] | np.ndarray,
    high: float | Sequence[float] | np.ndarray,
    bins: int | Sequence[int] = 10,
) -> float:
    """Return the fraction of the cells of a regular grid over the box that positions visit.

    The box [low, high] is cut into `bins` cells per axis; a position outside the box counts
    in the nearest border cell (a particle against a wall is in the cell at that wall).

    :param positions: array (T, d), usually d = 2, of finite positions
    :param low: lower corner of the box, a scalar or one value per axis
    :param high: upper corner of the box (> low on every axis)
    :param bins: cells per axis, an int or one positive int per axis
    :return: visited cells / all cells, in (0, 1]
    """
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[0] < 1 or pos.shape[1] < 1:
        raise ValueError(f"positions must have shape (T, d) with T, d >= 1, got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise ValueError("positions must be finite; got NaN or infinite values")
    d = pos.shape[1]
    lo = np.broadcast_to(np.asarray(low, dtype=np.float64), (d,))
    hi = np.broadcast_to(np.asarray(high, dtype=np.float64), (d,))
    if not np.all(hi > lo):
        raise ValueError(f"high must exceed low on every axis, got low={low!r}, high={high!r}")
    counts = np.broadcast_to(np.asarray(bins), (d,))
    if counts.dtype.kind not in "iu" or np.any(counts < 1):
        raise ValueError(f"bins must be a positive int or one per axis, got {bins!r}")
    cell = np.floor((pos - lo) / (hi - lo) * counts).astype(np.int64)
    cell = np.clip(cell, 0, counts - 1)
    visited = np.unique(np.ravel_multi_index(cell.T, tuple(counts)))
    return visited.size / int(np.prod(counts))
