"""The custom mazes' layout (section 4.2, figure 7), shared by the v0 ball and the v1 Point.

Pure data: importing it loads neither MuJoCo nor gymnasium-robotics.
"""

from __future__ import annotations

# "#" wall, "." free, "S" start, "G" goal cell; row 0 is the top (north) of the maze.
LAYOUT = (
    "#########",
    "#G#...#G#",
    "#.#.#.#.#",
    "#.#.#...#",
    "#...#####",
    "###.#...#",
    "#...#.#.#",
    "#S#...#G#",
    "#########",
)
"""The maze: the start bottom-left, a corridor to each of the three other corners, which are dead
ends of one another. Shortest paths from the start in cells: top-left 10, bottom-right 12,
top-right 16 (through the north branch, past the top-left's turn-off)."""

CORNERS = {"top_left": (1, 1), "top_right": (1, 7), "bottom_right": (7, 7)}
"""The goal cells (row, column) of :data:`LAYOUT`."""

START_CELL = (7, 1)
"""The start cell (row, column), bottom-left."""


def check_corners(goals: tuple[str, ...]) -> None:
    """Raise ValueError for a name that is not one of :data:`CORNERS`."""
    unknown = sorted(set(goals) - set(CORNERS))
    if unknown:
        raise ValueError(f"unknown corners {unknown}; choose one of: {', '.join(CORNERS)}")
