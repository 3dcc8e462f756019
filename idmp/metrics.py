"""Trajectory comparison metrics. Inputs are arrays of shape (T, d) in the same units.

Control metrics (envelope violations, tracking errors) live in :mod:`idmp.control`; obstacle
clearance is a property of the simulated scene.
"""

from __future__ import annotations

import numpy as np


def _pair(a, b) -> tuple[np.ndarray, np.ndarray]:
    a, b = np.atleast_2d(np.asarray(a, dtype=float)), np.atleast_2d(np.asarray(b, dtype=float))
    if a.shape != b.shape:
        raise ValueError(f"trajectories must have the same shape, got {a.shape} and {b.shape}")
    return a, b


def mse(a, b) -> float:
    """Mean squared (Euclidean) error: :math:`\\frac{1}{T}\\sum_k \\lVert a_k - b_k \\rVert^2`.

    Squared distances, so the figure does not depend on how many dimensions carry the motion (a planar
    stroke stored in 3-D with z = 0 scores as in 2-D); ``rmse`` is its square root.
    """
    a, b = _pair(a, b)
    return float(np.mean(np.sum((a - b) ** 2, axis=1)))


def rmse(a, b) -> float:
    """Root mean squared Euclidean distance.

    :math:`\\sqrt{\\frac{1}{T}\\sum_k \\lVert a_k - b_k \\rVert^2}`.
    """
    a, b = _pair(a, b)
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


def max_deviation(a, b) -> float:
    """Largest Euclidean distance between corresponding samples."""
    a, b = _pair(a, b)
    return float(np.max(np.linalg.norm(a - b, axis=1)))


def dtw_distance(a, b) -> float:
    """Dynamic-time-warping distance (Euclidean local cost), by ``dtaidistance``'s C implementation.

    Unlike the other metrics, it compares shapes regardless of timing; the two trajectories may
    have different lengths.
    """
    from dtaidistance import dtw_ndim

    a = np.ascontiguousarray(np.atleast_2d(np.asarray(a, dtype=float)))
    b = np.ascontiguousarray(np.atleast_2d(np.asarray(b, dtype=float)))
    if a.shape[1] != b.shape[1]:
        raise ValueError(
            f"trajectories must have the same number of dimensions, got {a.shape[1]} and {b.shape[1]}"
        )
    return float(dtw_ndim.distance(a, b, use_c=True))


def jerk_cost(t, x) -> float:
    """Integrated squared jerk :math:`\\int \\lVert \\dddot x \\rVert^2 dt` (finite differences).

    A smoothness measure.
    """
    t = np.asarray(t, dtype=float)
    x = np.atleast_2d(np.asarray(x, dtype=float))
    jerk = x
    for _ in range(3):
        jerk = np.gradient(jerk, t, axis=0, edge_order=2)
    # One-sided differences at the ends are not accurate to third order: leave two samples out there.
    inner = slice(2, -2) if t.size > 8 else slice(None)
    return float(np.trapezoid(np.sum(jerk[inner] ** 2, axis=1), t[inner]))
