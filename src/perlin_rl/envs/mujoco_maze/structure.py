"""Maze structures as grids of cell characters, and where each cell sits in the world.

A structure is a tuple of equal-length strings; row ``i``, column ``j`` is the cell centred at
``(j * scale, i * scale)`` minus the robot cell's centre, so the agent starts at the origin and
row indices grow with y (upstream mujoco-maze's convention: its printed lists are upside down).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

WALL = "B"
"""An immovable block: a wall box (and wall segments for the manual collision)."""
EMPTY = "."
"""Free floor."""
ROBOT = "R"
"""Free floor where the agent starts."""
CHASM = "C"
"""A hole in the elevated floor (mazes with a chasm are raised by ``maze_height * scale``)."""
BALL = "O"
"""A free object ball (Billiard), pushed by the agent through MuJoCo contacts."""
XY_BLOCK = "M"
"""A block that slides in x and y (Push, BlockMaze)."""
YZ_BLOCK = "Y"
"""A block that slides in y and falls in z (Fall): shrunk to 0.99 of a cell, limited joints."""

CELLS = (WALL, EMPTY, ROBOT, CHASM, BALL, XY_BLOCK, YZ_BLOCK)
"""Every cell character a structure may hold."""

Structure = tuple[str, ...]


def parse(rows: Sequence[str]) -> Structure:
    """Check a structure's rows and return them as a tuple.

    :param rows: equal-length strings of :data:`CELLS`, exactly one :data:`ROBOT` among them.
    :raises ValueError: ragged rows, an unknown cell, or not exactly one robot cell.
    """
    structure = tuple(rows)
    if not structure or len({len(r) for r in structure}) != 1:
        raise ValueError(f"maze rows must be non-empty and of equal length, got {structure!r}")
    unknown = sorted({c for r in structure for c in r} - set(CELLS))
    if unknown:
        raise ValueError(f"unknown maze cells {unknown}; choose one of: {', '.join(CELLS)}")
    robots = sum(r.count(ROBOT) for r in structure)
    if robots != 1:
        raise ValueError(f"a maze needs exactly one robot cell '{ROBOT}', got {robots}")
    return structure


def cells(structure: Structure) -> Iterator[tuple[int, int, str]]:
    """Yield ``(row, column, cell)`` of every cell, row-major as upstream iterates."""
    for i, row in enumerate(structure):
        for j, cell in enumerate(row):
            yield i, j, cell


def robot_offset(structure: Structure, scale: float) -> tuple[float, float]:
    """Return the robot cell's unshifted centre ``(j * scale, i * scale)``: the world origin."""
    for i, j, cell in cells(structure):
        if cell == ROBOT:
            return j * scale, i * scale
    raise ValueError(f"no robot cell '{ROBOT}' in the maze")


def cell_center(i: int, j: int, structure: Structure, scale: float) -> tuple[float, float]:
    """Return the world ``(x, y)`` of the centre of cell ``(i, j)``."""
    x0, y0 = robot_offset(structure, scale)
    return j * scale - x0, i * scale - y0


def is_free(cell: str) -> bool:
    """Whether a cell is open floor for the wall segments (upstream ``is_empty``)."""
    return cell in (EMPTY, ROBOT)


def has_chasm(structure: Structure) -> bool:
    """Whether the maze has a chasm, so its floor is elevated."""
    return any(CHASM in row for row in structure)


def has_movable(structure: Structure) -> bool:
    """Whether the maze has a movable block, so contacts are made stiffer."""
    return any(XY_BLOCK in row or YZ_BLOCK in row for row in structure)


def xy_limits(structure: Structure, scale: float) -> tuple[float, float, float, float]:
    """Return ``(xmin, xmax, ymin, ymax)`` of the non-wall cells' extent (the obs bounds)."""
    free = [(i, j) for i, j, cell in cells(structure) if cell != WALL]
    rows = [i for i, _ in free]
    cols = [j for _, j in free]
    x0, y0 = robot_offset(structure, scale)
    return (
        (min(cols) - 0.5) * scale - x0,
        (max(cols) + 0.5) * scale - x0,
        (min(rows) - 0.5) * scale - y0,
        (max(rows) + 0.5) * scale - y0,
    )
