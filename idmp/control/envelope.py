r"""Performance envelope and the asymmetric barrier Lyapunov terms of (35)-(36).

The joint tracking error ``e = q_d - q`` must stay inside the prescribed envelope (Section 4.1)

.. math::

    -k_1 v(t) < e_i(t) < k_2 v(t), \qquad v(t) = (v_0 - v_\infty) e^{-\kappa t} + v_\infty,
    \qquad \dot v(t) = -\kappa (v_0 - v_\infty) e^{-\kappa t}.

With the active bound :math:`b_i = k_2 v` for :math:`e_i > 0` and :math:`b_i = k_1 v` otherwise
(the switch :math:`h_i` of (36)), the barrier Lyapunov function is

.. math::

    V_1 = \frac{k_b}{2} \sum_i \ln \frac{b_i^2}{b_i^2 - e_i^2}                       \tag{35}

and the barrier feedback, the term that cancels :math:`\partial V_1 / \partial e` in the closed loop, is

.. math::

    F_i(e) = k_b \frac{e_i}{b_i^2 - e_i^2}.                                            \tag{43}

Corrections to the printed equations (the mathematics wins):

* (35) prints the lower branch as :math:`\ln\big((k_1 v)^2 / (e^2 - (k_1 v)^2)\big)`; inside the
  envelope its argument is negative.  The consistent term is :math:`\ln\big((k_1 v)^2/((k_1 v)^2 - e^2)\big)`.
* (43) calls :math:`F` "positive but limited".  It has the sign of :math:`e` and is *unbounded*:
  :math:`|F_i| \to \infty` as :math:`e_i` approaches the envelope.  That unboundedness is what keeps
  :math:`V_1` finite and hence the error inside the envelope.  The printed :math:`k_2, k_1` factors
  in the numerators come from differentiating the log without normalising by :math:`b_i`; they only
  rescale :math:`k_b`.

A 1 kHz loop cannot realise an infinite stiffness, so :func:`barrier_feedback` takes an optional
``xi_max`` (fraction of the envelope) at which the normalised error is clipped; the pure function
(``xi_max=None``) grows without bound and is what the tests check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from idmp.control._jit import maybe_njit
from idmp.errors import ParameterError


@dataclass(frozen=True)
class Envelope:
    """Exponentially shrinking performance envelope.

    Parameters
    ----------
    v0 : float
        Initial half-width scale ``v(0)`` (rad). Default 0.02.
    vinf : float
        Final half-width scale ``v(inf)`` (rad). Default 0.005 (about 1 mm at the pen tip).
    kappa : float
        Decay rate (1/s). Default 2.0. The controller needs ``Lambda > kappa``.
    k1, k2 : float or array (n,)
        Lower / upper bound factors: ``-k1 v <= e <= k2 v``. Default 1.0.
    """

    v0: float = 0.02
    vinf: float = 0.005
    kappa: float = 2.0
    k1: ArrayLike = 1.0
    k2: ArrayLike = 1.0

    def __post_init__(self) -> None:
        if not (self.v0 >= self.vinf > 0 and self.kappa >= 0):
            raise ParameterError(
                f"envelope needs v0 >= vinf > 0 and kappa >= 0, got v0={self.v0!r}, vinf={self.vinf!r}, "
                f"kappa={self.kappa!r}"
            )
        if np.any(np.asarray(self.k1) <= 0) or np.any(np.asarray(self.k2) <= 0):
            raise ParameterError(
                f"envelope factors k1, k2 must be positive, got k1={self.k1!r}, k2={self.k2!r}"
            )

    def v(self, t: ArrayLike) -> np.ndarray:
        """``v(t)``."""
        return (self.v0 - self.vinf) * np.exp(-self.kappa * np.asarray(t, dtype=float)) + self.vinf

    def v_dot(self, t: ArrayLike) -> np.ndarray:
        """``v'(t)``; note ``v'/v >= -kappa`` for all t, the bound the proof uses."""
        return -self.kappa * (self.v0 - self.vinf) * np.exp(-self.kappa * np.asarray(t, dtype=float))

    def bounds(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds ``(-k1 v(t), k2 v(t))``, shapes (T, n) after broadcasting."""
        v = self.v(t)[..., None]
        return -np.asarray(self.k1, dtype=float) * v, np.asarray(self.k2, dtype=float) * v


def active_bound(e: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> np.ndarray:
    """Magnitude of the bound on the side of ``e``: ``h_i`` of (36) picks ``k2 v`` for e > 0."""
    e = np.asarray(e, dtype=float)
    return np.where(e > 0, np.asarray(upper, dtype=float), -np.asarray(lower, dtype=float))


def blf_value(e: ArrayLike, lower: ArrayLike, upper: ArrayLike, k_b: float = 1.0) -> np.ndarray:
    """Asymmetric barrier Lyapunov function ``V_1`` of (35) (consistent sign), summed over the last axis.

    Returns ``inf`` where any error component is on or outside the envelope.
    """
    e = np.asarray(e, dtype=float)
    b2 = active_bound(e, lower, upper) ** 2
    gap = b2 - e**2
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(gap > 0, np.log(b2 / np.where(gap > 0, gap, 1.0)), np.inf)
    return 0.5 * k_b * terms.sum(axis=-1)


def barrier_feedback(
    e: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    k_b: float = 1.0,
    xi_max: float | None = None,
) -> np.ndarray:
    """Barrier feedback ``F(e) = k_b e / (b^2 - e^2)`` of (43), elementwise.

    Parameters
    ----------
    e : array (..., n)
        Joint tracking error ``q_d - q``.
    lower, upper : array (..., n)
        Envelope bounds ``-k1 v`` and ``k2 v``.
    k_b : float
        Barrier gain (N m rad).
    xi_max : float, optional
        If given, the normalised error ``xi = e / b`` is clipped to ``[-xi_max, xi_max]`` first, so
        the feedback stays finite (and the discrete loop stable) on and beyond the envelope.  Without
        it the feedback grows without bound towards the envelope and is ``+-inf`` on or beyond it.
    """
    e = np.asarray(e, dtype=float)
    lower, upper = np.broadcast_arrays(np.asarray(lower, float), np.asarray(upper, float), e)[:2]
    with np.errstate(divide="ignore", invalid="ignore"):
        out = _barrier_core(e, lower, upper, k_b, np.inf if xi_max is None else xi_max)
    xi = e / active_bound(e, lower, upper)
    return np.where(np.abs(xi) >= 1.0, np.sign(e) * np.inf, out) if xi_max is None else out


def _barrier_core(
    e: np.ndarray, lower: np.ndarray, upper: np.ndarray, k_b: float, xi_max: float
) -> np.ndarray:
    """``k_b xi / (b (1 - xi^2))`` with ``xi = clip(e / b)``: (43) written for numba and numpy alike."""
    b = np.where(e > 0, upper, -lower)
    xi = np.minimum(np.maximum(e / b, -xi_max), xi_max)
    return k_b * xi / (b * (1.0 - xi * xi))


barrier_core = maybe_njit(_barrier_core)
"""Compiled :func:`_barrier_core` for the control loop (same source)."""
