"""The kinds of world a skill is executed in, named once for the configuration, the simulation and the
runs it records."""

from __future__ import annotations

import enum

__all__ = ["SceneKind"]


class SceneKind(enum.StrEnum):
    """The world a skill is executed in: the writing plane, or the plane plus experiment 3's obstacle
    (:mod:`pipeline.geometry.obstacle`)."""

    plane = "plane"
    obstacle = "obstacle"
