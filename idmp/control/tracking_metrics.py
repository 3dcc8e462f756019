"""Tracking metrics of a closed-loop run: joint errors, Cartesian error, envelope violations."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from idmp.validation import keyword_default


def joint_rms(e: ArrayLike) -> np.ndarray:
    """RMS of each joint's error over time, (T, n) -> (n,)."""
    return np.sqrt(np.mean(np.asarray(e, dtype=float) ** 2, axis=0))


def joint_max(e: ArrayLike) -> np.ndarray:
    """Maximum absolute error of each joint, (T, n) -> (n,)."""
    return np.max(np.abs(np.asarray(e, dtype=float)), axis=0)


def cartesian_rmse(x: ArrayLike, x_ref: ArrayLike) -> float:
    """RMS of the Euclidean distance between executed and planned points, (T, 3) x2 -> float."""
    d = np.asarray(x, dtype=float) - np.asarray(x_ref, dtype=float)
    return float(np.sqrt(np.mean(np.sum(d**2, axis=-1))))


def outside_envelope(e: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> np.ndarray:
    """Per sample: is any joint's error on or outside ``[lower, upper]``? (T, n) -> (T,) bool."""
    e = np.asarray(e, dtype=float)
    return np.any((e <= lower) | (e >= upper) | ~np.isfinite(e), axis=-1)


def envelope_violations(t: ArrayLike, e: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> dict[str, float]:
    """Envelope violations: number of episodes, total duration (s), first time (nan if none)."""
    t = np.asarray(t, dtype=float)
    out = outside_envelope(e, lower, upper)
    if not out.any():
        return {"count": 0, "duration": 0.0, "first_time": float("nan")}
    starts = np.flatnonzero(np.diff(np.concatenate([[0], out.astype(int)])) == 1)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    return {"count": int(len(starts)), "duration": float(out.sum() * dt), "first_time": float(t[starts[0]])}


def first_window_error(t: ArrayLike, x: ArrayLike, x_ref: ArrayLike, window: float = 1.0) -> float:
    """Cartesian RMSE over the first ``window`` seconds (the learning-transient measure)."""
    t = np.asarray(t, dtype=float)
    m = t - t[0] <= window
    return cartesian_rmse(np.asarray(x)[m], np.asarray(x_ref)[m])


def tracking_summary(
    t: ArrayLike,
    e: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    x: ArrayLike,
    x_ref: ArrayLike,
    window: float = keyword_default(first_window_error, "window"),
) -> dict[str, float]:
    """All of the above in one flat dict (units: rad, m, s); ``window`` as :func:`first_window_error`."""
    out: dict[str, float] = {}
    for i, (r, m) in enumerate(zip(joint_rms(e), joint_max(e))):
        out[f"joint{i}_rms"], out[f"joint{i}_max"] = float(r), float(m)
    out["cartesian_rmse"] = cartesian_rmse(x, x_ref)
    out["first_second_rmse"] = first_window_error(t, x, x_ref, window)
    v = envelope_violations(t, e, lower, upper)
    out["violations"], out["violation_duration"], out["first_violation_time"] = (
        float(v["count"]),
        v["duration"],
        v["first_time"],
    )
    return out
