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
from .integrate import input_grid, integrate_on_grid, integrate_uniform_positions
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
        plan = PreparedRollout(self, t, x0, g, tau, xd0)
        if forcing_values is not None and (not plan.uniform or forcing_values.shape != (plan.t.size, plan.d)):
            raise ValueError(
                f"forcing_values must have shape ({plan.t.size}, {plan.d}) on a uniform t, "
                f"got {forcing_values.shape}"
            )
        f = self.forcing(plan.s) if forcing_values is None else forcing_values
        if not derivatives:
            return plan.positions(f)
        # On a non-uniform t the input was evaluated on the finer grid; the acceleration needs it at t.
        f_at_t = None if plan.uniform else self.forcing(phase(plan.t, plan.tau, self.o))
        return plan.derivatives(f, f_at_t)

    def _check_fitted(self) -> None:
        if not hasattr(self, "x0_"):
            raise ValueError(f"this {type(self).__name__} is not fitted yet")


class PreparedRollout:
    """The part of a rollout of eq. (1) that does not depend on the forcing term.

    Validates the arguments of :meth:`Primitive.rollout` and computes, once, the forcing gain
    :math:`S`, the grid on which the input is needed (``t`` itself when uniform) with its phases
    ``s``, and the forcing-free part :math:`K g + P(s)` of the input. A caller that integrates many
    forcing terms under the same arguments (IDMP growth: one stop-criterion rollout per increment)
    prepares once and calls :meth:`positions` per forcing term; every value is computed by the same
    operations as in :meth:`Primitive.rollout`, so the results are the same bit for bit.

    Parameters
    ----------
    primitive : Primitive
        A fitted primitive: its ``K``, ``D``, ``o``, scaling and defaults are used (not its forcing
        term, which the caller evaluates at :attr:`s`).
    t, x0, g, tau, xd0
        As for :meth:`Primitive.rollout`.

    Attributes
    ----------
    t : ndarray, shape (T,)
        The validated sample times, from 0.
    s : ndarray, shape (T',)
        Phases at which the forcing term is needed, ``T' = T`` when :attr:`uniform`.
    uniform : bool
        Whether ``t`` is uniform (then :meth:`Primitive.rollout` also accepts ``forcing_values``).
    """

    def __init__(self, primitive: Primitive, t, x0=None, g=None, tau=None, xd0=None) -> None:
        primitive._check_fitted()
        t = check_time(t)
        self.t = t - t[0]
        self.d = d = primitive.n_dims_
        self.x0 = primitive.x0_ if x0 is None else check_point(x0, d, "x0")
        self.g = primitive.g_ if g is None else check_point(g, d, "g")
        self.tau = primitive.tau_ if tau is None else check_positive(tau, "tau")
        xd0 = primitive.xd0_ if xd0 is None else check_point(xd0, d, "xd0")
        self.gain = primitive.gain(self.x0, self.g)
        self.K, self.D, self.o, self.scaling = primitive.K, primitive.D, primitive.o, primitive.scaling
        self.v0 = self.tau * xd0
        self.grid, self.uniform = input_grid(self.t)
        self.s = phase(self.grid, self.tau, self.o)
        self._offset = self._forcing_free_input(self.s)

    def _forcing_free_input(self, s: np.ndarray) -> np.ndarray:
        """:math:`K g + P(s)`, to which :meth:`input` adds :math:`S f(s)`."""
        return self.K * self.g + scaling.goal_term(self.scaling, self.x0, self.g, self.K, s)

    def input(self, f: np.ndarray) -> np.ndarray:
        """Input :math:`u = K g + P(s) + S f(s)` of eq. (1) on the grid, for the forcing term ``f`` there."""
        return self._offset + f @ self.gain.T

    def _integrate(self, u: np.ndarray, velocity: bool):
        return integrate_on_grid(
            self.t, self.grid, self.uniform, u, self.x0, self.v0, self.tau, self.K, self.D, velocity=velocity
        )

    def positions(self, f: np.ndarray) -> np.ndarray:
        """Positions at :attr:`t`, shape (T, d), for the forcing term ``f`` at the phases :attr:`s`."""
        return self._integrate(self.input(f), velocity=False)[0]

    def positions_many(self, forcings: list[np.ndarray]) -> list[np.ndarray]:
        """:meth:`positions` for several forcing terms, the same values bit for bit.

        On a uniform ``t`` they are integrated together
        (:func:`~idmp.integrate.integrate_uniform_positions`).
        """
        if not self.uniform or len(forcings) < 2:
            return [self.positions(f) for f in forcings]
        dt = self.t[1] - self.t[0]  # as integrate_on_grid takes it (t has at least 3 samples)
        inputs = [self.input(f) for f in forcings]
        return integrate_uniform_positions(dt, inputs, self.x0, self.v0, self.tau, self.K, self.D)

    def derivatives(self, f: np.ndarray, f_at_t: np.ndarray | None = None):
        """``(x, xd, xdd)`` at :attr:`t` for the forcing term ``f`` at the phases :attr:`s`.

        A non-uniform ``t`` also needs ``f_at_t``, the forcing term at the phases of ``t`` itself
        (on a uniform one that is ``f``).
        """
        u = self.input(f)
        x, v = self._integrate(u, velocity=True)
        if not self.uniform:
            u = self._forcing_free_input(phase(self.t, self.tau, self.o)) + f_at_t @ self.gain.T
        vdot = (u - self.K * x - self.D * v) / self.tau
        return x, v / self.tau, vdot / self.tau
