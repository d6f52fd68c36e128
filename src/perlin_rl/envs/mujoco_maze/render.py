"""A top-down picture of a maze, drawn with numpy (no OpenGL needed, so it works headless).

World y points up in the picture. Walls dark grey, chasms black, goals as discs in their
colour, movable blocks red, balls blue, the agent orange with a line along its heading.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from perlin_rl.envs.mujoco_maze.structure import CHASM, WALL, Structure, cells, robot_offset

_FLOOR = (222, 235, 222)
_WALL = (90, 90, 90)
_CHASM = (20, 20, 20)
_AGENT = (220, 110, 30)
_BLOCK = (230, 40, 40)
_BALL = (40, 40, 200)


class TopDownPainter:
    """Draws frames of one maze at a fixed size.

    :param structure: the maze grid.
    :param scale: the cell size.
    :param pixels_per_cell: the resolution.
    """

    def __init__(self, structure: Structure, scale: float, pixels_per_cell: int = 32) -> None:
        self.scale = scale
        self.ppc = pixels_per_cell
        h, w = len(structure), len(structure[0])
        self.x0, self.y0 = robot_offset(structure, scale)
        self.height, self.width = h * pixels_per_cell, w * pixels_per_cell
        base = np.empty((self.height, self.width, 3), dtype=np.uint8)
        base[:] = _FLOOR
        for i, j, cell in cells(structure):
            if cell in (WALL, CHASM):
                rows = self._rows(i)
                base[rows, j * self.ppc : (j + 1) * self.ppc] = _WALL if cell == WALL else _CHASM
        self.base = base
        yy, xx = np.mgrid[0 : self.height, 0 : self.width]
        # The world coordinates of each pixel's centre.
        self._px = (xx + 0.5) / self.ppc * scale - scale / 2 - self.x0
        self._py = (self.height - yy - 0.5) / self.ppc * scale - scale / 2 - self.y0

    def _rows(self, i: int) -> slice:
        top = self.height - (i + 1) * self.ppc
        return slice(top, top + self.ppc)

    def _disc(
        self, img: np.ndarray, xy: Sequence[float], radius: float, rgb: Sequence[int]
    ) -> None:
        mask = (self._px - xy[0]) ** 2 + (self._py - xy[1]) ** 2 <= radius**2
        img[mask] = rgb

    def draw(
        self,
        agent_xy: Sequence[float],
        heading: float | None,
        goals: Sequence[tuple[Sequence[float], float, Sequence[float]]],
        blocks: Sequence[Sequence[float]] = (),
        balls: Sequence[Sequence[float]] = (),
    ) -> np.ndarray:
        """Return an ``(H, W, 3)`` uint8 frame.

        :param agent_xy: the agent's position.
        :param heading: the agent's heading (a line is drawn along it), or None.
        :param goals: ``(position, radius, rgb in [0, 1])`` of each goal.
        :param blocks: the movable blocks' positions (drawn as squares of a cell).
        :param balls: the object balls' positions.
        """
        img = self.base.copy()
        for pos, radius, rgb in goals:
            self._disc(img, pos, max(radius, 0.1 * self.scale), [int(255 * c) for c in rgb])
        half = self.scale / 2
        for bx, by, *_ in blocks:
            img[(np.abs(self._px - bx) <= half) & (np.abs(self._py - by) <= half)] = _BLOCK
        for pos in balls:
            self._disc(img, pos, 1.0, _BALL)
        self._disc(img, agent_xy, 0.5, _AGENT)
        if heading is not None:
            for t in np.linspace(0.0, 1.1, 12):
                tip = (agent_xy[0] + t * np.cos(heading), agent_xy[1] + t * np.sin(heading))
                self._disc(img, tip, 0.12, _AGENT)
        return img
