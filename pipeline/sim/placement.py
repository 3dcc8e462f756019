"""Where a task (demonstrations in a task frame, metres) sits in the arm's workspace.

Task frames: the writing plane / table top is ``z = 0``; for the obstacle task the start is the origin
and the targets lie along ``+x``.  The arm's base frame is the world frame of the simulation (its base
plate stands on the table at the origin, ``z`` up).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


class Anchor(enum.StrEnum):
    """Which task point ``sim.placement`` puts at its translation: the task frame's origin (the committed
    data: LASA ends there, the letters and the obstacle task start there), each skill's own goal
    (recordings in a device's frame, whose origin is somewhere inside the device), or that goal lowered
    to the plan's lowest point (``lowest``: a demonstration recorded in the air, whose strokes go below
    its goal, is executed above the writing plane, touching it only where it comes lowest)."""

    origin = "origin"
    goal = "goal"
    lowest = "lowest"

    def point(self, goal: np.ndarray, x: np.ndarray) -> np.ndarray:
        """The task point of a plan ``x`` (T, 3) towards ``goal`` that goes to the placement's
        translation."""
        if self is Anchor.origin:
            return np.zeros(3)
        goal = np.array(goal, dtype=float)
        if self is Anchor.lowest:
            goal[2] = float(np.min(x[:, 2]))
        return goal


@dataclass(frozen=True)
class Placement:
    """Similarity transform task -> world: ``x_w = translation + scale * Rz(yaw) x_task``.

    Parameters
    ----------
    translation : (3,)
        Task origin in the world (m). Default (0.26, -0.06, 0): in front of and beside the arm, on the
        table.
    yaw : float
        Rotation of the task frame about the vertical (rad). Default pi/2: the task's x axis (start to
        targets) runs across the arm's reach, so the arm never reaches over the obstacle with the pen
        down beyond it (with yaw 0 the forearm would hit a 3-block obstacle on the way to the central
        target).
    scale : float
        Uniform scale (1 = demonstrations in metres, as recorded). Default 1.
    """

    translation: tuple[float, float, float] = (0.26, -0.06, 0.0)
    yaw: float = float(np.pi / 2)
    scale: float = 1.0

    @property
    def rotation(self) -> np.ndarray:
        """``Rz(yaw)``."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def to_world(self, x: ArrayLike) -> np.ndarray:
        """Task -> world for points (..., 3)."""
        return np.asarray(self.translation) + self.scale * np.asarray(x, dtype=float) @ self.rotation.T

    def to_task(self, x: ArrayLike) -> np.ndarray:
        """World -> task for points (..., 3)."""
        return (np.asarray(x, dtype=float) - np.asarray(self.translation)) @ self.rotation / self.scale

    def vector_to_world(self, v: ArrayLike) -> np.ndarray:
        """Task -> world for velocities/accelerations (no translation)."""
        return self.scale * np.asarray(v, dtype=float) @ self.rotation.T
