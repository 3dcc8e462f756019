"""Smooth synthetic demonstrations for the library tests (closed forms, no data files)."""

from __future__ import annotations

import numpy as np


def curve(
    n_samples: int = 400, duration: float = 1.5, *, closed_y: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """A 2-D minimum-jerk-like stroke with a loop, starting and ending at rest."""
    t = np.linspace(0.0, duration, n_samples)
    u = t / duration
    blend = 10 * u**3 - 15 * u**4 + 6 * u**5  # minimum-jerk profile: zero velocity/acceleration at both ends
    x = np.column_stack(
        [
            0.12 * blend + 0.02 * np.sin(2 * np.pi * blend),
            (0.0 if closed_y else 0.05 * blend)
            + 0.03 * np.sin(np.pi * blend) ** 2 * np.cos(3 * np.pi * blend),
        ]
    )
    return t, x


def curve_3d(n_samples: int = 400, duration: float = 1.5) -> tuple[np.ndarray, np.ndarray]:
    t, x = curve(n_samples, duration)
    z = 0.02 * np.sin(np.pi * t / duration) ** 2
    return t, np.column_stack([x, z])
