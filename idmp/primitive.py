"""Discrete movement primitive: the transformation system of eq. (1) driven by a forcing term.

.. math::

    \\tau \\dot v = K (g - x) - D v + P(s) + S f(s), \\qquad \\tau \\dot x = v,

with the phase :math:`s` of eq. (3) and the gain :math:`S` and extra term :math:`P` of the scaling
(:mod:`idmp.scaling`). :class:`Primitive` integrates it for whatever forcing term :math:`f(s)` a
subclass defines: :math:`\\theta^T \\Psi(s)` of a :class:`~idmp.DMP`, the truncated local models of
a :class:`~idmp.DMPPlus`, or the grown forcing term of eq. (22) of a
:class:`~idmp.TransitionState`. Every primitive rolls out, generalises to a new start, goal and
duration, saves and loads; only a DMP is fitted.
"""

from __future__ import annotations

import os
from abc import ABC, abstractmethod

import numpy as np

from . import persistence, scaling
from .integrate import integrate, is_uniform
from .phase import phase
from .validation import check_point, check_positive, check_time


class Primitive(ABC):
    """A rollout-able, saveable movement primitive; see the module docstring.

    Subclasses provide the forcing term :meth:`forcing`, the transformation system's ``K``, ``D``,
    ``o`` and ``scaling`` and the fitted attributes below.

    Attributes
    ----------
    x0_, g_, xd0_ : ndarray, shape (d,)
        Default start, goal and start velocity of a rollout.
    tau_ : float
        Default duration, seconds.
    n_dims_ : int
        Number of dimensions ``d``.
    degenerate_ : ndarray of bool, shape (d,)
        Dimensions not scaled by ``g - x0``.
    reference_ : ndarray, shape (d,)
        Demonstrated :math:`g - x_0`, origin of the ``"rotation"`` scaling.
    """

    K: float
    D: float
    o: float
    scaling: str

    @abstractmethod
    def forcing(self, s: np.ndarray) -> np.ndarray:
        """Forcing term :math:`f(s)`, shape (T, d), at the phases ``s``."""

    @abstractmethod
    def save(self, path: str | os.PathLike) -> None:
        """Write the primitive to exactly ``path``, one portable ``.npz`` (see :mod:`idmp.persistence`)."""

    @classmethod
    def load(cls, path: str | os.PathLike) -> Primitive:
        """Read a file written by ``save``; it must hold this class (or a subclass of it).

        :func:`idmp.load` reads any kind.
        """
        return persistence.load(path, cls)

    def gain(self, x0: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Forcing gain :math:`S` for start ``x0`` and goal ``g`` (see :mod:`idmp.scaling`)."""
        return scaling.forcing_gain(self.scaling, x0, g, self.K, self.degenerate_, self.reference_)

    def rollout(
        self,
        t,
        x0=None,
        g=None,
        tau=None,
        xd0=None,
        *,
        derivatives: bool = False,
        forcing_values: np.ndarray | None = None,
    ):
        """Integrate eq. (1) over the sample times ``t``, generalising start, goal and duration.

        Parameters
        ----------
        t : array_like, shape (T,)
            Sample times, strictly increasing; the movement starts at ``t[0]``.
        x0, g : array_like, shape (d,), optional
            New start and goal (default: the demonstrated ones).
        tau : float, optional
            New duration, seconds (default: the demonstrated one); the phase is
            :math:`s = \\exp(-o (t - t_0) / \\tau)`.
        xd0 : array_like, shape (d,), optional
            Start velocity (default: the demonstrated one).
        derivatives : bool
            Also return velocity and acceleration.
        forcing_values : ndarray, shape (T, d), optional
            The forcing term already evaluated at the phases of ``t`` (callers that have it, such
            as IDMP growth, skip re-evaluating it); ``t`` must then be uniform.

        Returns
        -------
        x : ndarray, shape (T, d)
            Positions; with ``derivatives=True`` a tuple ``(x, xd, xdd)``.
        """
        self._check_fitted()
        t = check_time(t)
        t = t - t[0]
        d = self.n_dims_
        x0 = self.x0_ if x0 is None else check_point(x0, d, "x0")
        g = self.g_ if g is None else check_point(g, d, "g")
        tau = self.tau_ if tau is None else check_positive(tau, "tau")
        xd0 = self.xd0_ if xd0 is None else check_point(xd0, d, "xd0")
        gain = self.gain(x0, g)

        if forcing_values is not None and (not is_uniform(t) or forcing_values.shape != (t.size, d)):
            raise ValueError(
                f"forcing_values must have shape ({t.size}, {d}) on a uniform t, got {forcing_values.shape}"
            )

        def input_at(times: np.ndarray) -> np.ndarray:
            s = phase(times, tau, self.o)
            f = self.forcing(s) if forcing_values is None else forcing_values
            return self.K * g + scaling.goal_term(self.scaling, x0, g, self.K, s) + f @ gain.T

        x, v = integrate(t, input_at, x0, tau * xd0, tau, self.K, self.D)
        if not derivatives:
            return x
        vdot = (input_at(t) - self.K * x - self.D * v) / tau
        return x, v / tau, vdot / tau

    def _check_fitted(self) -> None:
        if not hasattr(self, "x0_"):
            raise ValueError(f"this {type(self).__name__} is not fitted yet")
