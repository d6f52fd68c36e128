"""The Point agent's manual wall collision: upstream's segment-crossing test and reflection.

Pure numpy, vectorised over the wall segments; no MuJoCo. The walls are the block faces that
border open floor, pushed out by the agent's radius, so the agent's centre is the moving point.
"""

from __future__ import annotations

import math

import numpy as np

from perlin_rl.envs.mujoco_maze.structure import WALL, Structure, cells, is_free, robot_offset

_NEIGHBORS = ((0, -1), (-1, 0), (0, 1), (1, 0))  # (dx, dy), upstream's order
_MIN_MOVE = 1e-8  # a move shorter than this never collides


def _cross(ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray) -> np.ndarray:
    """Return the z of the 2-d cross product, ``Im(conj(a) * b)`` of upstream's complex numbers."""
    return ax * by - ay * bx


def wall_segments(structure: Structure, scale: float, radius: float) -> np.ndarray:
    """Return the collision segments, shape ``(n, 2, 2)``: ``[k] = (p1, p2)``.

    For each wall cell and each of its four neighbours that is open floor (:func:`is_free`;
    outside the grid counts as closed), the face towards it, moved out by ``radius``, in
    upstream's order and orientation.

    :param structure: the maze grid.
    :param scale: the cell size.
    :param radius: the agent's collision radius (Point: 0.4).
    """
    h, w = len(structure), len(structure[0])
    x0, y0 = robot_offset(structure, scale)
    offset = scale * 0.5 + radius
    segments = []
    for i, j, cell in cells(structure):
        if cell != WALL:
            continue
        yb, xb = i * scale - y0, j * scale - x0
        min_x, max_x, min_y, max_y = xb - offset, xb + offset, yb - offset, yb + offset
        for dx, dy in _NEIGHBORS:
            ni, nj = i + dy, j + dx
            if not (0 <= ni < h and 0 <= nj < w and is_free(structure[ni][nj])):
                continue
            p1 = (max_x if dx == 1 else min_x, max_y if dy == 1 else min_y)
            p2 = (min_x if dx == -1 else max_x, min_y if dy == -1 else max_y)
            segments.append((p1, p2))
    return np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)


class WallCollider:
    """Upstream's ``CollisionDetector`` over precomputed segments.

    :param segments: the output of :func:`wall_segments`.
    """

    def __init__(self, segments: np.ndarray) -> None:
        self.segments = segments
        self._p1 = segments[:, 0]
        self._v = segments[:, 1] - segments[:, 0]
        self._norm2 = np.sum(self._v**2, axis=1)
        self._lo = segments.min(axis=1)
        self._hi = segments.max(axis=1)

    def may_cross(self, old: np.ndarray, new: np.ndarray) -> np.ndarray:
        """Return, for a batch of moves, whether `detect` can find a crossing at all.

        The bounding-box filter of `detect` with its own comparisons, over many moves at once:
        a move for which this is False crosses no wall (`detect` returns None).

        :param old: the moves' starts, (n, 2)
        :param new: the moves' ends, (n, 2)
        :return: (n,) bool
        """
        hi, lo = np.maximum(old, new)[:, None], np.minimum(old, new)[:, None]
        return ((self._lo <= hi) & (self._hi >= lo)).all(axis=2).any(axis=1)

    def detect(self, old: np.ndarray, new: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Return the first wall crossing of the move ``old -> new``, or None.

        Among the segments the move crosses (both endpoints of each on opposite sides of, or
        on, the other's line), the crossing nearest to ``old``, the first in segment order on a
        tie.

        :return: ``(point, rest)``: the crossing point and the vector from it to the mirror
            image of ``new`` in the wall's line.
        """
        move = new - old
        if math.hypot(move[0], move[1]) <= _MIN_MOVE:
            return None
        # Only segments whose bounding box meets the move's can be crossed (an exact filter:
        # the test below runs on them alone, with upstream's arithmetic).
        near = np.flatnonzero(
            ((self._lo <= np.maximum(old, new)) & (self._hi >= np.minimum(old, new))).all(axis=1)
        )
        if near.size == 0:
            return None
        p1, p2, v = self._p1[near], self.segments[near, 1], self._v[near]
        vx, vy = v[:, 0], v[:, 1]
        to_old = old - p1
        to_new = new - p1
        wall_sides = _cross(vx, vy, to_old[:, 0], to_old[:, 1]) * _cross(
            vx, vy, to_new[:, 0], to_new[:, 1]
        )
        from_p1 = p1 - old
        from_p2 = p2 - old
        move_sides = _cross(move[0], move[1], from_p1[:, 0], from_p1[:, 1]) * _cross(
            move[0], move[1], from_p2[:, 0], from_p2[:, 1]
        )
        crossed = np.flatnonzero((wall_sides <= 0.0) & (move_sides <= 0.0))
        if crossed.size == 0:
            return None
        hits = near[crossed]
        from_p2 = from_p2[crossed]
        vx, vy = self._v[hits, 0], self._v[hits, 1]
        a = _cross(vx, vy, move[0], move[1])
        b = _cross(vx, vy, from_p2[:, 0], from_p2[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            points = old + (b / a)[:, None] * move
        dist = np.hypot(points[:, 0] - old[0], points[:, 1] - old[1])
        # A move along a wall's own line (parallel, a == 0) has no crossing point; upstream
        # divides by zero there, we skip that wall.
        dist[~np.isfinite(dist)] = np.inf
        k = int(np.argmin(dist))
        if not np.isfinite(dist[k]):
            return None
        wall = hits[k]
        # Mirror image of new in the wall's line: new + 2 (projection(new) - new).
        scale = np.dot(new - self._p1[wall], self._v[wall]) / self._norm2[wall]
        projection = self._p1[wall] + self._v[wall] * scale
        reflection = new + 2.0 * (projection - new)
        return points[k], reflection - points[k]

    def resolve(self, old: np.ndarray, new: np.ndarray, restitution: float) -> np.ndarray | None:
        """Return where a move ends after bouncing off a wall; None if it crosses no wall.

        Upstream's rule: ``point + restitution * rest``, unless that move crosses a wall
        again, in which case the agent stays at ``old``.
        """
        hit = self.detect(old, new)
        if hit is None:
            return None
        point, rest = hit
        bounced = point + restitution * rest
        return old.copy() if self.detect(old, bounced) is not None else bounced

    def _detect_many(self, old: np.ndarray, new: np.ndarray) -> tuple[np.ndarray, ...]:
        # `detect` over a batch of moves and every segment, the ones it would not look at
        # masked: the same elementwise arithmetic, so the same bits.
        move = new - old
        moving = np.array([math.hypot(x, y) for x, y in move.tolist()]) > _MIN_MOVE
        hi, lo = np.maximum(old, new)[:, None], np.minimum(old, new)[:, None]
        near = ((self._lo <= hi) & (self._hi >= lo)).all(axis=2)
        vx, vy = self._v[None, :, 0], self._v[None, :, 1]
        to_old, to_new = old[:, None] - self._p1, new[:, None] - self._p1
        wall_sides = _cross(vx, vy, to_old[..., 0], to_old[..., 1]) * _cross(
            vx, vy, to_new[..., 0], to_new[..., 1]
        )
        from_p1, from_p2 = self._p1 - old[:, None], self.segments[:, 1] - old[:, None]
        mx, my = move[:, 0:1], move[:, 1:2]
        move_sides = _cross(mx, my, from_p1[..., 0], from_p1[..., 1]) * _cross(
            mx, my, from_p2[..., 0], from_p2[..., 1]
        )
        crossed = near & (wall_sides <= 0.0) & (move_sides <= 0.0)
        a = _cross(vx, vy, mx, my)
        b = _cross(vx, vy, from_p2[..., 0], from_p2[..., 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            points = old[:, None] + (b / a)[..., None] * move[:, None]
            dist = np.hypot(points[..., 0] - old[:, 0:1], points[..., 1] - old[:, 1:2])
        dist = np.where(crossed & np.isfinite(dist), dist, np.inf)
        rows = np.arange(len(old))
        k = np.argmin(dist, axis=1)
        hit = moving & np.isfinite(dist[rows, k])
        point = points[rows, k]
        rest = np.zeros_like(point)
        for i in np.flatnonzero(hit):
            wall = k[i]
            scale = np.dot(new[i] - self._p1[wall], self._v[wall]) / self._norm2[wall]
            projection = self._p1[wall] + self._v[wall] * scale
            rest[i] = new[i] + 2.0 * (projection - new[i]) - point[i]
        return hit, point, rest

    def resolve_many(
        self, old: np.ndarray, new: np.ndarray, restitution: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """`resolve` for a batch of moves, with the same numbers bit for bit.

        :param old: the moves' starts, (n, 2)
        :param new: the moves' ends, (n, 2)
        :param restitution: the share of the move past the wall that bounces back
        :return: where each move ends (n, 2), and whether `resolve` returned a position (n,)
        """
        end = new.copy()
        hit, point, rest = self._detect_many(old, new)
        if hit.any():
            bounced = point[hit] + restitution * rest[hit]
            again, _, _ = self._detect_many(old[hit], bounced)
            end[hit] = np.where(again[:, None], old[hit], bounced)
        return end, hit
