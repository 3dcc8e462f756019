"""Geometry of the paper's experiment 3 (reaching over stacked blocks), in one place.

Task frame, metres: the base plane is ``z = 0``; the start is the origin; the obstacle is a stack of
``h`` 2 cm cubes (``h = 1..3``) occupying ``x in [0.05, 0.07]``, ``y in [-0.01, 0.01]``,
``z in [0, 0.02 h]``, with a lip 2 cm (x) by 8 cm (y) by 0.2 cm (z) lying on top, so the top of the
obstacle is at ``0.02 h + 0.002``.  Nine targets lie 2 cm apart on the base plane at ``x = 0.12``,
``y in {-0.08, -0.06, ..., 0.08}``.  The demonstration generator (:mod:`pipeline.datagen.make_data`) and the
simulation scenes import these numbers from here so the two never disagree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Box:
    """An axis-aligned box, ``lo`` and ``hi`` corners in metres."""

    name: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    @property
    def center(self) -> np.ndarray:
        return (np.asarray(self.lo) + np.asarray(self.hi)) / 2

    @property
    def half_extents(self) -> np.ndarray:
        return (np.asarray(self.hi) - np.asarray(self.lo)) / 2


@dataclass(frozen=True)
class ObstacleTask:
    """Constants of experiment 3 (metres)."""

    cube: float = 0.02
    obstacle_x: tuple[float, float] = (0.05, 0.07)
    lip_size: tuple[float, float, float] = (0.02, 0.08, 0.002)
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    target_x: float = 0.12
    target_spacing: float = 0.02
    n_targets: int = 9
    clearance: float = 0.01
    heights: tuple[int, ...] = (1, 2, 3)

    def top(self, h: int) -> float:
        """Height of the obstacle's top surface (the lip) for a stack of ``h`` cubes."""
        return self.cube * h + self.lip_size[2]

    def boxes(self, h: int) -> tuple[Box, ...]:
        """The ``h`` cubes and the lip, bottom to top."""
        if h < 1:
            raise ValueError(f"an obstacle needs at least one cube, got h={h}")
        x0, x1 = self.obstacle_x
        half = self.cube / 2
        cubes = tuple(
            Box(f"cube_{k}", (x0, -half, self.cube * k), (x1, half, self.cube * (k + 1))) for k in range(h)
        )
        lx, ly, lz = self.lip_size
        xc = (x0 + x1) / 2
        z = self.cube * h
        lip = Box("lip", (xc - lx / 2, -ly / 2, z), (xc + lx / 2, ly / 2, z + lz))
        return cubes + (lip,)

    def targets(self) -> np.ndarray:
        """The nine targets, ``(9, 3)``, ordered by ``y``."""
        k = np.arange(self.n_targets) - (self.n_targets - 1) / 2
        return np.column_stack(
            [np.full(self.n_targets, self.target_x), k * self.target_spacing, np.zeros(self.n_targets)]
        )

    @property
    def central_target(self) -> np.ndarray:
        return self.targets()[self.n_targets // 2]


OBSTACLE = ObstacleTask()


def obstacle_boxes(h: int, task: ObstacleTask = OBSTACLE) -> tuple[Box, ...]:
    """Boxes of the obstacle ``h`` cubes high (see :meth:`ObstacleTask.boxes`)."""
    return task.boxes(h)
