"""The Point agent's step: upstream's unicycle kinematics, pure numpy.

The action ``(forward, turn)`` changes the state directly: the heading turns by ``turn``
(wrapped once into [-pi, pi]), then the position moves ``forward`` along the new heading.
Upstream then clips the velocities to :data:`.agents.POINT_VELOCITY_LIMIT` and runs one
physics step, in which the remaining velocity (reset noise, wall contacts) moves the point too.
"""

from __future__ import annotations

import math

import numpy as np

from perlin_rl.envs.mujoco_maze.agents import POINT_VELOCITY_LIMIT


def wrap_heading(heading: float) -> float:
    """Add or subtract one turn if the heading left [-pi, pi] (upstream wraps only once)."""
    if heading < -math.pi:
        return heading + 2.0 * math.pi
    if heading > math.pi:
        return heading - 2.0 * math.pi
    return heading


def point_kinematics(
    qpos: np.ndarray, qvel: np.ndarray, action: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return the state the physics step starts from: ``(qpos, qvel)`` after the action.

    :param qpos: the whole qpos; entries 0, 1, 2 are x, y and heading of the point, the rest
        (movable blocks, balls) is left as it is.
    :param qvel: the whole qvel; every entry is clipped, as upstream does.
    :param action: ``(forward, turn)``, already clipped to the action box.
    """
    qpos = qpos.copy()
    heading = wrap_heading(float(qpos[2] + action[1]))
    qpos[2] = heading
    qpos[0] += math.cos(heading) * action[0]
    qpos[1] += math.sin(heading) * action[0]
    return qpos, np.minimum(np.maximum(qvel, -POINT_VELOCITY_LIMIT), POINT_VELOCITY_LIMIT)


def point_kinematics_many(
    qpos: np.ndarray, qvel: np.ndarray, action: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """`point_kinematics` for a batch of envs, with the same numbers bit for bit.

    The same operations elementwise; cos and sin are `math`'s per env, as the one-env step
    takes them (numpy's own may differ in the last bit on some CPUs).

    :param qpos: (n, nq) the envs' qpos
    :param qvel: (n, nv) their qvel
    :param action: (n, 2) their actions, already clipped to the action box
    """
    qpos = qpos.copy()
    heading = qpos[:, 2] + action[:, 1]
    heading = np.where(
        heading < -math.pi,
        heading + 2.0 * math.pi,
        np.where(heading > math.pi, heading - 2.0 * math.pi, heading),
    )
    qpos[:, 2] = heading
    qpos[:, 0] += np.array([math.cos(h) for h in heading.tolist()]) * action[:, 0]
    qpos[:, 1] += np.array([math.sin(h) for h in heading.tolist()]) * action[:, 0]
    return qpos, np.minimum(np.maximum(qvel, -POINT_VELOCITY_LIMIT), POINT_VELOCITY_LIMIT)
