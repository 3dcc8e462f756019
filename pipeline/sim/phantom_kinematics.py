"""Analytic kinematics of the PHANToM-like arm (``phantom.urdf``).

The arm is a waist rotation ``q1`` about the vertical axis followed by a planar shoulder/elbow pair
``(q2, q3)`` in the vertical plane that the waist turns.  The pen is fixed perpendicular to the forearm
(pointing down when the forearm is horizontal), so with ``phi = q2 + q3`` the pen tip is

.. math::

    r &= l_1 \\cos q_2 + l_2 \\cos\\phi + l_p \\sin\\phi, \\qquad
    z  = h + l_1 \\sin q_2 + l_2 \\sin\\phi - l_p \\cos\\phi, \\\\
    x &= r \\cos q_1, \\qquad y = r \\sin q_1,

i.e. a two-link planar arm whose second link has length ``L = hypot(l2, lp)`` and an angle offset
``beta = atan2(lp, l2)``.  That makes the inverse kinematics closed-form (elbow-up branch, the way a
PHANTOM is held).  The parallelogram that drives the real elbow (the URDF's passive crank and link,
see :mod:`pipeline.sim.structure`) changes the dynamics, not this geometry: the forearm hangs from
the upper arm's end.  All numbers come from the URDF, so the kinematics cannot drift from the model that
pybullet simulates; ``tests/pipeline/sim/test_sim.py`` checks both against each other.

A desired joint trajectory follows from a Cartesian plan ``x(t)`` through the Jacobian:
``q_d' = J^{-1} x'`` and ``q_d'' = J^{-1} (x'' - J' q_d')``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from idmp.control._jit import maybe_njit

URDF_PATH = Path(__file__).with_name("phantom.urdf")


@dataclass(frozen=True)
class ArmGeometry:
    """Kinematic parameters of the arm (metres, radians).

    Attributes
    ----------
    l1, l2 : float
        Upper-arm and forearm lengths.
    lp : float
        Pen length (forearm end to pen tip, perpendicular to the forearm).
    h : float
        Height of the shoulder axis above the arm's base frame (the table top).
    q_lower, q_upper : tuple of float
        Joint limits of waist, shoulder, elbow.
    tip_radius : float
        Radius of the pen tip's collision sphere (its centre is the end-effector point).
    """

    l1: float
    l2: float
    lp: float
    h: float
    q_lower: tuple[float, float, float]
    q_upper: tuple[float, float, float]
    tip_radius: float

    @property
    def L(self) -> float:
        """Length of the equivalent second link (forearm plus pen)."""
        return math.hypot(self.l2, self.lp)

    @property
    def beta(self) -> float:
        """Angle of the equivalent second link below the forearm axis."""
        return math.atan2(self.lp, self.l2)

    @classmethod
    def from_urdf(cls, path: str | Path = URDF_PATH) -> ArmGeometry:
        """Read the geometry from the joint origins of ``phantom.urdf``."""
        root = ET.parse(path).getroot()
        joints = {j.get("name"): j for j in root.iter("joint")}

        def origin(name: str) -> np.ndarray:
            return np.array([float(v) for v in joints[name].find("origin").get("xyz").split()])

        def limits(name: str) -> tuple[float, float]:
            lim = joints[name].find("limit")
            return float(lim.get("lower")), float(lim.get("upper"))

        tip_link = next(link for link in root.iter("link") if link.get("name") == "pen_tip")
        radius = float(tip_link.find("collision/geometry/sphere").get("radius"))
        lims = [limits(n) for n in ("waist", "shoulder", "elbow")]
        return cls(
            l1=float(origin("elbow")[0]),
            l2=float(origin("pen_mount")[0]),
            lp=float(-origin("pen_tip_joint")[2]),
            h=float(origin("waist")[2] + origin("shoulder")[2]),
            q_lower=tuple(lo for lo, _ in lims),
            q_upper=tuple(hi for _, hi in lims),
            tip_radius=radius,
        )


def _planar(q: np.ndarray, g: ArmGeometry) -> tuple[np.ndarray, ...]:
    """Radial distance, height and their partials for joint angles ``q`` of shape (..., 3)."""
    q2, phi = q[..., 1], q[..., 1] + q[..., 2]
    s2, c2, sp, cp = np.sin(q2), np.cos(q2), np.sin(phi), np.cos(phi)
    r = g.l1 * c2 + g.l2 * cp + g.lp * sp
    z = g.h + g.l1 * s2 + g.l2 * sp - g.lp * cp
    dr3 = -g.l2 * sp + g.lp * cp
    dz3 = g.l2 * cp + g.lp * sp
    return r, z, -g.l1 * s2 + dr3, dr3, r, dz3  # dz2 == r: d/dq2 of z is the radial distance


def forward(q: np.ndarray, g: ArmGeometry) -> np.ndarray:
    """Pen-tip position in the base frame, (..., 3) -> (..., 3)."""
    q = np.asarray(q, dtype=float)
    r, z, *_ = _planar(q, g)
    return np.stack([r * np.cos(q[..., 0]), r * np.sin(q[..., 0]), z], axis=-1)


def jacobian(q: np.ndarray, g: ArmGeometry) -> np.ndarray:
    """Translational Jacobian d x / d q of the pen tip, (..., 3) -> (..., 3, 3)."""
    q = np.asarray(q, dtype=float)
    r, _, dr2, dr3, dz2, dz3 = _planar(q, g)
    s1, c1 = np.sin(q[..., 0]), np.cos(q[..., 0])
    J = np.zeros(q.shape[:-1] + (3, 3))
    J[..., 0, 0], J[..., 0, 1], J[..., 0, 2] = -r * s1, c1 * dr2, c1 * dr3
    J[..., 1, 0], J[..., 1, 1], J[..., 1, 2] = r * c1, s1 * dr2, s1 * dr3
    J[..., 2, 1], J[..., 2, 2] = dz2, dz3
    return J


def _jt_f_into(
    q: np.ndarray, fx: float, fy: float, fz: float, scale: float, lengths: np.ndarray, out: np.ndarray
) -> None:
    """``scale J(q)^T (fx, fy, fz)`` into ``out`` in scalar maths (numba-compilable, allocation-free);
    ``lengths = (l1, l2, lp)``."""
    l1, l2, lp = lengths[0], lengths[1], lengths[2]
    fx, fy, fz = fx * scale, fy * scale, fz * scale
    q1, q2, q3 = q[0], q[1], q[2]
    phi = q2 + q3
    s2, c2, sp, cp = math.sin(q2), math.cos(q2), math.sin(phi), math.cos(phi)
    s1, c1 = math.sin(q1), math.cos(q1)
    r = l1 * c2 + l2 * cp + lp * sp
    dr3 = -l2 * sp + lp * cp
    dr2 = -l1 * s2 + dr3
    dz3 = l2 * cp + lp * sp
    fr = c1 * fx + s1 * fy
    out[0], out[1], out[2] = r * (c1 * fy - s1 * fx), dr2 * fr + r * fz, dr3 * fr + dz3 * fz


jacobian_transpose_into = maybe_njit(_jt_f_into)
"""Compiled :func:`_jt_f_into` for the fused control loop (same source)."""


def _jt_f(q: np.ndarray, f: tuple[float, float, float], scale: float, lengths: np.ndarray) -> np.ndarray:
    """``scale J(q)^T f`` in scalar maths (numba-compilable); ``lengths = (l1, l2, lp)``."""
    out = np.empty(3)
    jacobian_transpose_into(q, f[0], f[1], f[2], scale, lengths, out)
    return out


jacobian_transpose_kernel = maybe_njit(_jt_f)
"""Compiled :func:`_jt_f` for the control loop (same source)."""


class UnreachableError(ValueError):
    """A planned point the arm cannot reach; ``index`` and ``point`` (base frame) say which."""

    def __init__(self, message: str, index: int, point: np.ndarray) -> None:
        super().__init__(message)
        self.index, self.point = index, point


def inverse(x: np.ndarray, g: ArmGeometry, *, margin: float = 1e-3, r_min: float = 0.01) -> np.ndarray:
    """Elbow-up inverse kinematics, (T, 3) or (3,) pen-tip positions -> joint angles.

    Parameters
    ----------
    x : ndarray
        Pen-tip positions in the base frame.
    g : ArmGeometry
    margin : float
        Points whose elbow cosine is within ``margin`` of +-1 (fully stretched or folded, where the
        Jacobian is singular) count as unreachable.
    r_min : float
        Minimum horizontal distance from the waist axis (the waist is singular on it).

    Raises
    ------
    UnreachableError
        A ``ValueError`` naming the first sample index and point that is out of reach or outside the
        joint limits.
    """
    x = np.asarray(x, dtype=float)
    pts = np.atleast_2d(x)
    r = np.hypot(pts[:, 0], pts[:, 1])
    zs = pts[:, 2] - g.h
    L = g.L
    cos3 = (r**2 + zs**2 - g.l1**2 - L**2) / (2 * g.l1 * L)
    bad = (np.abs(cos3) > 1.0 - margin) | (r < r_min) | ~np.isfinite(cos3)
    q3p = -np.arccos(np.clip(cos3, -1.0, 1.0))  # elbow up: the effective link bends downwards
    q2 = np.arctan2(zs, r) - np.arctan2(L * np.sin(q3p), g.l1 + L * np.cos(q3p))
    q = np.stack([np.arctan2(pts[:, 1], pts[:, 0]), q2, q3p + g.beta], axis=-1)
    bad |= np.any((q < np.array(g.q_lower)) | (q > np.array(g.q_upper)), axis=1)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise UnreachableError(
            f"target sample {i} at {np.round(pts[i], 5).tolist()} m (arm base frame) is outside the "
            f"reachable workspace (reach {abs(g.l1 - L):.4f}..{g.l1 + L:.4f} m from the shoulder at "
            f"height {g.h} m, joint limits {g.q_lower}..{g.q_upper}); {int(bad.sum())} of "
            f"{len(pts)} samples are unreachable",
            i,
            pts[i],
        )
    return q if x.ndim == 2 else q[0]


def joint_plan(
    t: np.ndarray,
    x: np.ndarray,
    g: ArmGeometry,
    *,
    xd: np.ndarray | None = None,
    xdd: np.ndarray | None = None,
    fd_step: float = 1e-6,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Desired joint trajectory ``(q_d, q_d', q_d'')`` from a Cartesian plan.

    ``x'`` and ``x''`` are taken as given or else second-order finite differences on ``t``;
    ``J' q_d'`` is the directional derivative of the analytic Jacobian along ``q_d'`` (central
    difference of step ``fd_step``).  Raises the :func:`inverse` ``ValueError`` for an unreachable
    sample before anything is simulated.
    """
    t = np.asarray(t, dtype=float)
    q = inverse(x, g)
    xd = np.gradient(x, t, axis=0, edge_order=2) if xd is None else np.asarray(xd, dtype=float)
    xdd = np.gradient(xd, t, axis=0, edge_order=2) if xdd is None else np.asarray(xdd, dtype=float)
    J = jacobian(q, g)
    qd = np.linalg.solve(J, xd[..., None])[..., 0]
    Jdot_qd = np.einsum(
        "tij,tj->ti",
        (jacobian(q + fd_step * qd, g) - jacobian(q - fd_step * qd, g)) / (2 * fd_step),
        qd,
    )
    qdd = np.linalg.solve(J, (xdd - Jdot_qd)[..., None])[..., 0]
    return q, qd, qdd
