"""Synthetic reference paths (task frame, metres) for tests and benchmarks.

Stand-ins for the pipeline's learned skills: a letter-like cursive stroke on the writing plane and a
path from the obstacle task's start over the obstacle to a target.  Both start and end at rest
(minimum-jerk timing).
"""

from __future__ import annotations

import numpy as np

from pipeline.geometry.paths import minimum_jerk
from pipeline.sim.scenes import OBSTACLE_X, START, TARGETS, obstacle_top


def letter_like(
    duration: float = 4.0, dt: float = 1e-3, size: float = 0.04, loops: float = 2.0, skew: float = 0.3
) -> tuple[np.ndarray, np.ndarray]:
    """A cursive, looping stroke of ``loops`` loops on the plane ``z = 0``; returns ``(t, x)``."""
    t = np.arange(0.0, duration + dt / 2, dt)
    s = minimum_jerk((t - t[0]) / (t[-1] - t[0]))
    w = 2 * np.pi * loops * s
    x = size * (s + 0.25 * np.sin(w) + skew * 0.1 * np.sin(0.5 * w))
    y = size * 0.35 * (1 - np.cos(w)) + size * 0.2 * s
    return t, np.stack([x, y, np.zeros_like(t)], axis=1)


def obstacle_like(
    n_blocks: int = 1,
    target: tuple[float, float, float] = TARGETS[len(TARGETS) // 2],
    clearance: float = 0.015,
    duration: float = 3.0,
    dt: float = 1e-3,
) -> tuple[np.ndarray, np.ndarray]:
    """From the start over the obstacle to ``target``; the path clears the lip by ``clearance``."""
    t = np.arange(0.0, duration + dt / 2, dt)
    s = minimum_jerk((t - t[0]) / (t[-1] - t[0]))
    x0, g = np.asarray(START), np.asarray(target)
    x = x0 + s[:, None] * (g - x0)
    # sin^2 bump: its value over the obstacle's x-range is at least min over that range
    s_lo, s_hi = (np.asarray(OBSTACLE_X) - x0[0]) / (g[0] - x0[0])
    bump_min = min(np.sin(np.pi * s_lo) ** 2, np.sin(np.pi * s_hi) ** 2)
    x[:, 2] = (obstacle_top(n_blocks) + clearance) / bump_min * np.sin(np.pi * s) ** 2
    return t, x
