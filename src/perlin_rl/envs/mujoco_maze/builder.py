"""The maze builder: an agent's MJCF plus the task's walls, platforms, blocks, balls and goals.

Mirrors upstream's ``MazeEnv.__init__`` element for element and in the same order, so that the
compiled model (and so the physics) is the same as upstream's on the same MuJoCo.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

from perlin_rl.envs.mujoco_maze.agents import AGENT_XML
from perlin_rl.envs.mujoco_maze.structure import (
    BALL,
    CHASM,
    WALL,
    XY_BLOCK,
    YZ_BLOCK,
    Structure,
    cells,
    has_chasm,
    has_movable,
    robot_offset,
)
from perlin_rl.envs.mujoco_maze.tasks import TaskSpec

MAZE_HEIGHT = 0.5
"""Wall height in cells (upstream's ``maze_height``); also the elevation of mazes with chasms."""
BALL_SIZE = 1.0
"""The object ball's radius (upstream's ``OBJECT_BALL_SIZE``)."""
_BLUE = "0.1 0.1 0.7 1"


@dataclass(frozen=True)
class MazeModel:
    """A built maze.

    :param xml: the MJCF text.
    :param movable: the movable blocks' body names, in structure order.
    :param balls: the object balls' body names, in structure order.
    :param scale: the cell size.
    """

    xml: str
    movable: tuple[str, ...]
    balls: tuple[str, ...]
    scale: float


def _geom(parent: ET.Element, **attrib: str) -> None:
    ET.SubElement(parent, "geom", {k.rstrip("_"): v for k, v in attrib.items()})


def _joint(parent: ET.Element, **attrib: str) -> None:
    ET.SubElement(parent, "joint", {k.rstrip("_"): v for k, v in attrib.items()})


def _movable_block(
    world: ET.Element, cell: str, name: str, pos: tuple[float, float, float], scale: float,
    height_offset: float,
) -> None:  # fmt: skip
    x, y, h = pos
    falling = cell == YZ_BLOCK
    # Falling blocks are shrunk a little so that they drop through the chasm.
    size = scale * 0.5 * (0.99 if falling else 1.0)
    body = ET.SubElement(world, "body", name=f"movable_{name}", pos=f"{x} {y} {h}")
    _geom(
        body, name=f"block_{name}", pos="0 0 0", size=f"{size} {size} {h}", type_="box",
        mass="0.001" if falling else "0.0002", contype="1", conaffinity="1",
        rgba="0.9 0.1 0.1 1",
    )  # fmt: skip
    slide = {"armature": "0", "damping": "0.0", "margin": "0.01", "pos": "0 0 0", "type": "slide"}
    planar = {"limited": "true" if falling else "false", "range": f"{-scale} {scale}", **slide}
    if cell == XY_BLOCK:
        _joint(body, axis="1 0 0", name=f"movable_x_{name}", **planar)
    _joint(body, axis="0 1 0", name=f"movable_y_{name}", **planar)
    if falling:
        _joint(body, axis="0 0 1", name=f"movable_z_{name}", limited="true",
               range=f"{-height_offset} 0", **slide)  # fmt: skip


def _object_ball(world: ET.Element, name: str, x: float, y: float) -> None:
    body = ET.SubElement(world, "body", name=f"objball_{name}", pos=f"{x} {y} 0")
    _geom(
        body, type_="sphere", name=f"objball_{name}_geom", size=f"{BALL_SIZE}",
        pos=f"0.0 0.0 {BALL_SIZE}", rgba=_BLUE, contype="1", conaffinity="1",
        solimp="0.9 0.99 0.001", mass=f"{0.0001 * BALL_SIZE**3}",
    )  # fmt: skip
    _joint(body, name=f"objball_{name}_x", axis="1 0 0", pos="0 0 0.0", type_="slide")
    _joint(body, name=f"objball_{name}_y", axis="0 1 0", pos="0 0 0", type_="slide")
    _joint(body, name=f"objball_{name}_rot", axis="0 0 1", pos="0 0 0", type_="hinge",
           limited="false")  # fmt: skip


def build_maze(agent: str, task: TaskSpec, scale: float) -> MazeModel:
    """Build the MJCF of an agent in a task's maze.

    :param agent: ``"Point"``, ``"Ant"`` or ``"Swimmer"``.
    :param task: the task (structure and goals).
    :param scale: the cell size (:meth:`TaskSpec.scale_for` for upstream's).
    """
    root = AGENT_XML[agent]()
    world = root.find("worldbody")
    structure: Structure = task.structure
    elevated = has_chasm(structure)
    height_offset = MAZE_HEIGHT * scale if elevated else 0.0
    if elevated:
        root.find(".//body[@name='torso']").set("pos", f"0 0 {0.75 + height_offset:.2f}")
    if has_movable(structure):
        # Stiffer contacts for pushing blocks, as upstream.
        root.find("default").find("geom").set("solimp", ".995 .995 .01")
    x0, y0 = robot_offset(structure, scale)
    h = MAZE_HEIGHT / 2 * scale
    half = scale * 0.5
    movable, balls = [], []
    for i, j, cell in cells(structure):
        x, y = j * scale - x0, i * scale - y0
        if elevated and cell != CHASM:
            _geom(world, name=f"elevated_{i}_{j}", pos=f"{x} {y} {h}", size=f"{half} {half} {h}",
                  type_="box", contype="1", conaffinity="1", rgba="0.9 0.9 0.9 1")  # fmt: skip
        if cell == WALL:
            _geom(world, name=f"block_{i}_{j}", pos=f"{x} {y} {h + height_offset}",
                  size=f"{half} {half} {h}", type_="box", contype="1", conaffinity="1",
                  rgba="0.4 0.4 0.4 1")  # fmt: skip
        elif cell in (XY_BLOCK, YZ_BLOCK):
            movable.append(f"movable_{i}_{j}")
            _movable_block(world, cell, f"{i}_{j}", (x, y, h), scale, height_offset)
        elif cell == BALL:
            balls.append(f"objball_{i}_{j}")
            _object_ball(world, f"{i}_{j}", x, y)
    for k, (goal, pos) in enumerate(zip(task.goals, task.goal_positions(scale), strict=True)):
        z = pos[2] if pos.shape[0] >= 3 else 0.0
        ET.SubElement(world, "site", name=f"goal_site{k}", pos=f"{pos[0]} {pos[1]} {z}",
                      size=f"{scale * 0.1}", rgba=" ".join(map(str, goal.rgb)) + " 1")  # fmt: skip
    return MazeModel(ET.tostring(root, encoding="unicode"), tuple(movable), tuple(balls), scale)
