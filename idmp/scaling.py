"""How the forcing term is scaled when start and goal change.

Eq. (1) writes the transformation system as

.. math:: \\tau \\dot v = K (g - x) - D v + P(s) + S f(s), \\qquad \\tau \\dot x = v,

and the three choices differ in the gain :math:`S` and the extra term :math:`P`:

``"diagonal"``
    As printed in the paper: :math:`S = \\mathrm{diag}(g - x_0)`, :math:`P = 0`. A dimension whose
    demonstrated :math:`g - x_0` is (nearly) zero cannot be scaled: dividing by it in eq. (5)
    amplifies noise without bound. Such a dimension is flagged *degenerate* at fit time
    (:class:`DegenerateGoalWarning`), its gain is fixed at 1 (the forcing term is learnt and
    reproduced in absolute units) and moving its goal does not rescale it.
``"none"``
    Pastor/Hoffmann (2009): :math:`S = K I`, :math:`P = -K (g - x_0) s`; nothing is divided, the
    forcing term does not scale with the goal, and generalisation is well defined everywhere.
``"rotation"``
    Ginesi et al. (2021): :math:`S = \\lVert g - x_0 \\rVert R`, with :math:`R` the rotation that
    maps the demonstrated direction of :math:`g - x_0` onto the new one; the whole forcing vector
    rotates and scales with the task, so a shape stays a shape when the goal moves sideways.
"""

from __future__ import annotations

import enum
import warnings

import numpy as np


class Scaling(enum.StrEnum):
    """Scaling of the forcing term with a new start and goal (see the module docstring)."""

    diagonal = "diagonal"
    none = "none"
    rotation = "rotation"


class DegenerateGoalWarning(UserWarning):
    """A dimension's demonstrated start and goal coincide, so it is not scaled by ``g - x0``."""


def degenerate_dimensions(
    scaling: str, starts: np.ndarray, goals: np.ndarray, ranges: np.ndarray, tol: float
) -> np.ndarray:
    """Dimensions that cannot be scaled by ``g - x0`` (arrays of shape (K, d) -> mask (d,)).

    For ``"diagonal"``: where ``|g_i - x0_i| <= tol * range_i`` in any demonstration. For
    ``"rotation"``: all dimensions, when ``||g - x0|| <= tol * ||range||`` in any demonstration
    (no direction to rotate). ``"none"`` divides by nothing.
    """
    tiny = np.finfo(float).tiny
    if scaling == Scaling.diagonal:
        return np.any(np.abs(goals - starts) <= tol * np.maximum(ranges, tiny), axis=0)
    if scaling == Scaling.rotation:
        short = np.linalg.norm(goals - starts, axis=1) <= tol * np.maximum(
            np.linalg.norm(ranges, axis=1), tiny
        )
        return np.full(starts.shape[1], bool(short.any()))
    return np.zeros(starts.shape[1], dtype=bool)


def warn_degenerate(mask: np.ndarray, tol: float) -> None:
    """Warn (:class:`DegenerateGoalWarning`) if start and goal coincide in any dimension.

    The warning names those dimensions and points at the code that called the fit (two frames up).

    Parameters
    ----------
    mask : ndarray of bool, shape (d,)
        The dimensions whose forcing term is learnt unscaled (:func:`degenerate_dimensions`).
    tol : float
        The relative tolerance the mask was made with, quoted in the message.
    """
    if mask.any():
        dims = ", ".join(str(i) for i in np.flatnonzero(mask))
        warnings.warn(
            f"start and goal coincide (|g - x0| <= {tol:g} x the movement's range) in dimension(s) {dims}: "
            "the forcing term there is learnt unscaled (gain 1) and does not scale with a new goal; "
            "use scaling='rotation' or 'none' to generalise such a skill",
            DegenerateGoalWarning,
            stacklevel=3,
        )


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation in the plane of ``a`` and ``b`` that maps direction ``a`` onto direction ``b``.

    Works in any dimension; it is the identity on the orthogonal complement of that plane. For
    opposite directions in more than one dimension the plane is not unique: one orthogonal to
    ``a`` is chosen deterministically.
    """
    d = a.size
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    if na == 0.0 or nb == 0.0:
        return np.eye(d)
    u, w = a / na, b / nb
    cos = float(np.clip(u @ w, -1.0, 1.0))
    if d == 1:
        return np.array([[np.sign(cos)]])
    perp = w - cos * u
    norm_perp = np.linalg.norm(perp)
    if norm_perp < 1e-12:
        if cos > 0:
            return np.eye(d)
        axis = np.eye(d)[np.argmin(np.abs(u))]
        perp = axis - (axis @ u) * u
        norm_perp = np.linalg.norm(perp)
    v = perp / norm_perp
    sin = np.sqrt(max(0.0, 1.0 - cos**2)) if norm_perp >= 1e-12 else 0.0
    plane = np.outer(u, u) + np.outer(v, v)
    return np.eye(d) - plane + cos * plane + sin * (np.outer(v, u) - np.outer(u, v))


def forcing_gain(
    scaling: str, x0: np.ndarray, g: np.ndarray, K: float, degenerate: np.ndarray, reference: np.ndarray
) -> np.ndarray:
    """Gain matrix :math:`S` (d, d) of the forcing term for start ``x0`` and goal ``g``.

    ``reference`` is the demonstrated :math:`g - x_0` (its direction is the rotation's origin).
    """
    if scaling == Scaling.none:
        return K * np.eye(x0.size)
    if scaling == Scaling.diagonal:
        return np.diag(np.where(degenerate, 1.0, g - x0))
    if degenerate.all() or np.linalg.norm(reference) == 0.0:
        return np.eye(x0.size)
    distance = np.linalg.norm(g - x0)
    return distance * rotation_between(reference, g - x0)


def goal_term(scaling: str, x0: np.ndarray, g: np.ndarray, K: float, s: np.ndarray) -> np.ndarray:
    """Extra term :math:`P(s)` of the transformation system, shape (T, d)."""
    if scaling == Scaling.none:
        return -K * np.outer(s, g - x0)
    return np.zeros((s.size, x0.size))
