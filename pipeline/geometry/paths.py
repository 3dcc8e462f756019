"""Paths in the task frame: planar paths lifted into 3-D, and the minimum-jerk timing profile that the
data generators and the synthetic reference paths share."""

from __future__ import annotations

import numpy as np

__all__ = ["as3d", "minimum_jerk"]


def as3d(x: np.ndarray) -> np.ndarray:
    """Positions as ``(T, 3)``: a planar path (LASA, letters) lies in the ``z = 0`` plane; a 1-D one on
    the x axis; columns past the third are dropped."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    if x.shape[1] >= 3:
        return x[:, :3]
    return np.hstack([x, np.zeros((x.shape[0], 3 - x.shape[1]))])


def minimum_jerk(u: np.ndarray) -> np.ndarray:
    """The minimum-jerk profile on the normalised time ``u`` (clipped to [0, 1]):

    .. math:: s(u) = 10 u^3 - 15 u^4 + 6 u^5,

    which rises from 0 to 1 with zero velocity and acceleration at both ends (Flash & Hogan 1985).
    """
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2)
