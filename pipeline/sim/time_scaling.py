r"""Whether the arm can follow a plan within its torque limit, and how much slower it must go if not.

Along a joint plan :math:`q_d(t)` the nominal model asks for

.. math:: \tau(t) = \underbrace{\hat M(q_d)\ddot q_d + \hat C(q_d, \dot q_d)\dot q_d}_{D(t)} + \hat G(q_d).

Executed ``r`` times slower (:math:`t \to r t`, the DMP's :math:`\tau \to r\tau`: the same path),
velocities scale by :math:`1/r` and accelerations by :math:`1/r^2`; :math:`\hat C` is linear in
:math:`\dot q`, so :math:`D` scales by :math:`1/r^2` and gravity not at all:

.. math:: \tau_r(t) = \hat G(q_d) + D(t) / r^2.

With :math:`u = 1/r^2 \in (0, 1]`, :math:`|G + u D| \le B` (the torque budget) is a convex condition
in :math:`u` that holds at :math:`u = 0` exactly when gravity alone is within the budget, so the
feasible :math:`u` form an interval :math:`[0, u^*]`, per sample and joint
:math:`u \le (B - \operatorname{sign}(D) G) / |D|`.  :func:`torque_demand` returns
:math:`r = \max(1, 1/\sqrt{u^*})`: the smallest stretch of the duration that keeps the nominal torque
within the budget (infinite where gravity alone exceeds it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["TorqueDemand", "nominal_torque", "stretched_times", "torque_demand"]


@dataclass(frozen=True)
class TorqueDemand:
    """The nominal torque a plan asks for, against a budget.

    Attributes
    ----------
    peak : float
        Largest :math:`|\\tau_i(t)|` along the plan, N m.
    joint : int
        The joint where it is.
    time : float
        When, seconds from the plan's start.
    budget : float
        The torque the plan may take, N m.
    scale : float
        The smallest factor :math:`r \\ge 1` by which the plan's duration must be stretched to stay within
        ``budget`` (1: it already does; ``inf``: gravity alone exceeds it).
    """

    peak: float
    joint: int
    time: float
    budget: float
    scale: float

    @property
    def within(self) -> bool:
        """The plan stays within the budget as it is."""
        return self.peak <= self.budget


def nominal_torque(
    M: np.ndarray, C: np.ndarray, G: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    r"""The nominal torque along a plan and its dynamic part :math:`D = \hat M \ddot q + \hat C \dot q`,
    each (T, n)."""
    dynamic = np.einsum("tij,tj->ti", M, qdd) + np.einsum("tij,tj->ti", C, qd)
    return dynamic + G, dynamic


def torque_demand(
    t: np.ndarray, M: np.ndarray, C: np.ndarray, G: np.ndarray, qd: np.ndarray, qdd: np.ndarray, budget: float
) -> TorqueDemand:
    """The nominal torque of a joint plan and the stretch that brings it within ``budget``.

    Parameters
    ----------
    t : (T,)
        Times, seconds.
    M, C : (T, n, n)
        Nominal mass and Coriolis matrices along the plan.
    G : (T, n)
        Nominal gravity torque along the plan.
    qd, qdd : (T, n)
        Planned joint velocities and accelerations.
    budget : float
        The torque the plan may take per joint, N m (> 0).
    """
    tau, dynamic = nominal_torque(M, C, G, qd, qdd)
    flat = int(np.argmax(np.abs(tau)))
    k, joint = divmod(flat, tau.shape[1])
    peak = float(np.abs(tau).ravel()[flat])
    if np.any(np.abs(G) > budget):
        scale = float("inf")
    else:
        moving = np.abs(dynamic) > 0
        allowed = (budget - np.sign(dynamic[moving]) * G[moving]) / np.abs(dynamic[moving])
        u = min(1.0, float(allowed.min())) if allowed.size else 1.0
        scale = 1.0 if u >= 1.0 else float(1.0 / np.sqrt(u))
    return TorqueDemand(peak, joint, float(t[k] - t[0]), float(budget), scale)


def stretched_times(t: np.ndarray, scale: float) -> np.ndarray:
    """The times of a plan executed ``scale`` times slower: :math:`t_0 + r (t - t_0)`."""
    t = np.asarray(t, dtype=float)
    return t if scale == 1.0 else t[0] + scale * (t - t[0])
