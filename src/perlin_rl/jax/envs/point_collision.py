"""The Point's manual wall collision in JAX: the numpy `WallCollider` over all segments at once.

Same segments (`perlin_rl.envs.mujoco_maze.collision.wall_segments`), same arithmetic, same
choice of wall: the crossing nearest to the move's start, the first in segment order on a tie.
Instead of selecting the crossed segments, every segment is computed and the others masked.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

_MIN_MOVE = 1e-8  # as the numpy collider: a shorter move never collides


class Walls(NamedTuple):
    """Precomputed wall segments (arrays of JAX's default float over the segments).

    :ivar p1: first endpoints, (n, 2)
    :ivar p2: second endpoints, (n, 2)
    :ivar v: p2 - p1, (n, 2)
    :ivar norm2: squared lengths, (n,)
    :ivar lo: bounding-box minima, (n, 2)
    :ivar hi: bounding-box maxima, (n, 2)
    """

    p1: jax.Array
    p2: jax.Array
    v: jax.Array
    norm2: jax.Array
    lo: jax.Array
    hi: jax.Array


def make_walls(segments: np.ndarray) -> Walls:
    """Return the JAX walls of `wall_segments`' output, shape (n, 2, 2).

    :param segments: the segments, `[k] = (p1, p2)`
    """
    p1, p2 = segments[:, 0], segments[:, 1]
    v = p2 - p1
    return Walls(
        *(
            jnp.asarray(x, dtype=float)
            for x in (p1, p2, v, np.sum(v**2, axis=1), segments.min(axis=1), segments.max(axis=1))
        )
    )


def _cross(ax: jax.Array, ay: jax.Array, bx: jax.Array, by: jax.Array) -> jax.Array:
    return ax * by - ay * bx


def detect(walls: Walls, old: jax.Array, new: jax.Array) -> tuple[jax.Array, jax.Array, jax.Array]:
    """Return the first wall crossing of the move `old -> new`.

    :param walls: the walls
    :param old: the move's start, (2,)
    :param new: the move's end, (2,)
    :return: (hit, point, rest): whether the move crosses a wall, the crossing point and the
        vector from it to the mirror image of `new` in that wall's line (both meaningless
        without a hit)
    """
    move = new - old
    moving = jnp.hypot(move[0], move[1]) > _MIN_MOVE
    near = jnp.all((walls.lo <= jnp.maximum(old, new)) & (walls.hi >= jnp.minimum(old, new)), 1)
    vx, vy = walls.v[:, 0], walls.v[:, 1]
    to_old, to_new = old - walls.p1, new - walls.p1
    wall_sides = _cross(vx, vy, to_old[:, 0], to_old[:, 1]) * _cross(
        vx, vy, to_new[:, 0], to_new[:, 1]
    )
    from_p1, from_p2 = walls.p1 - old, walls.p2 - old
    move_sides = _cross(move[0], move[1], from_p1[:, 0], from_p1[:, 1]) * _cross(
        move[0], move[1], from_p2[:, 0], from_p2[:, 1]
    )
    crossed = near & (wall_sides <= 0.0) & (move_sides <= 0.0)
    a = _cross(vx, vy, move[0], move[1])
    b = _cross(vx, vy, from_p2[:, 0], from_p2[:, 1])
    # A move along a wall's own line (a == 0) has no crossing point: that wall is skipped.
    parallel = a == 0.0
    points = old + (b / jnp.where(parallel, 1.0, a))[:, None] * move
    dist = jnp.hypot(points[:, 0] - old[0], points[:, 1] - old[1])
    dist = jnp.where(crossed & ~parallel & jnp.isfinite(dist), dist, jnp.inf)
    k = jnp.argmin(dist)
    hit = moving & jnp.isfinite(dist[k])
    scale = jnp.dot(new - walls.p1[k], walls.v[k]) / walls.norm2[k]
    projection = walls.p1[k] + walls.v[k] * scale
    reflection = new + 2.0 * (projection - new)
    return hit, points[k], reflection - points[k]


def resolve(
    walls: Walls, old: jax.Array, new: jax.Array, restitution: float
) -> tuple[jax.Array, jax.Array]:
    """Return where the move `old -> new` ends, and whether it hit a wall.

    The numpy collider's rule: `new` without a hit; else `point + restitution * rest`, unless
    that move crosses a wall again, in which case the agent stays at `old`. The hit is where
    the numpy collider returns a position (and the gymnasium env sets the state again).

    :param walls: the walls
    :param old: the move's start, (2,)
    :param new: the move's end, (2,)
    :param restitution: the share of the move past the wall that bounces back
    :return: the end position (2,) and the hit (bool scalar)
    """
    hit, point, rest = detect(walls, old, new)
    bounced = point + restitution * rest
    again, _, _ = detect(walls, old, bounced)
    return jnp.where(hit, jnp.where(again, old, bounced), new), hit
