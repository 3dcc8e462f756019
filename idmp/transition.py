"""Transition state of an incremental DMP: the grown forcing term, eqs. (11), (15), (17) and (22).

A state with ``m`` enhancement nodes, random nonlinear maps of the raw kernels :math:`\\Phi(s)` of
the DMP it was grown from (eq. 11),

.. math:: \\eta_j(s) = \\zeta(\\Phi(s) W_{ej} + \\beta_{ej}), \\qquad j = 1, \\dots, m,

where :math:`\\zeta` keeps :math:`\\eta_j > 0` (logistic by default; with ``tanh`` the sum
:math:`\\sum\\varphi + \\sum\\eta` could reach zero), has, with

.. math::
    \\Gamma = \\frac{\\sum_i \\varphi_i + \\sum_j \\eta_j}{\\sum_i \\varphi_i} \\;(15), \\qquad
    \\gamma_j = \\frac{\\eta_j s}{\\sum_j \\eta_j} \\;(17), \\qquad
    \\Upsilon = [\\gamma_1, \\dots, \\gamma_m],

the forcing term of eq. (22),

.. math:: f^N = \\theta^T\\Psi + (1/\\Gamma - 1)\\left(\\theta_C^T \\Psi - \\theta_U^T \\Upsilon\\right),

whose first term is the original skill, untouched. How :math:`\\theta_C, \\theta_U` are learnt is
:mod:`idmp.incremental`'s business; a :class:`TransitionState` only evaluates, rolls out and saves.
"""

from __future__ import annotations

import enum
import os

import numpy as np
from scipy.special import expit

from . import persistence
from .basis import TINY, normalized_features
from .dmp import DMP
from .primitive import Primitive
from .validation import check_choice


class Zeta(enum.StrEnum):
    """Transformation :math:`\\zeta` of the enhancement nodes, eq. (11); both keep :math:`\\eta > 0`."""

    logistic = "logistic"
    softplus = "softplus"


_ZETA_FUNCTIONS = {
    Zeta.logistic: expit,
    Zeta.softplus: lambda z: np.logaddexp(0.0, z),
}


def enhancement_nodes(Phi: np.ndarray, W_e: np.ndarray, beta_e: np.ndarray, zeta: Zeta | str) -> np.ndarray:
    """Enhancement nodes of eq. (11), :math:`\\eta_j(s) = \\zeta(\\Phi(s) W_{ej} + \\beta_{ej})`, (T, m)."""
    return _ZETA_FUNCTIONS[Zeta(zeta)](Phi @ W_e + beta_e)


def incremental_features(
    phi_sum: np.ndarray, s: np.ndarray, eta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Scaling :math:`\\Gamma` of eq. (15) and normalised node features :math:`\\Upsilon` of eq. (17).

    Returns
    -------
    Gamma : ndarray, shape (T,)
    Upsilon : ndarray, shape (T, m)
    """
    eta_sum = eta.sum(axis=1)
    gamma = (phi_sum + eta_sum) / np.maximum(phi_sum, TINY)
    upsilon = eta * (s / eta_sum)[:, None]
    return gamma, upsilon


def grown_forcing(
    f: np.ndarray,
    Psi: np.ndarray,
    gamma: np.ndarray,
    upsilon: np.ndarray,
    theta_C: np.ndarray,
    theta_U: np.ndarray,
) -> np.ndarray:
    """Grown forcing term, eq. (22): :math:`f + (1/\\Gamma - 1)(\\Psi\\theta_C - \\Upsilon\\theta_U)`."""
    return f + (1.0 / gamma - 1.0)[:, None] * (Psi @ theta_C - upsilon @ theta_U)


class TransitionState(Primitive):
    """One transition state of a grown skill: a primitive whose forcing term is eq. (22).

    It is not fitted (grow the :class:`~idmp.IDMP` it came from instead): it rolls out,
    generalises and saves like a DMP. The kernels, gains :math:`K, D`, decay :math:`o`, scaling and
    original weights :math:`\\theta` are those of the DMP ``base`` it was grown from (read through,
    never copied); its own are the nodes and modification weights, and the start, goal and duration
    of the trajectory it was grown towards.

    Parameters
    ----------
    base : DMP
        The fitted DMP the skill was grown from.
    W_e : ndarray, shape (n, m)
    beta_e : ndarray, shape (m,)
        Parameters of the ``m`` enhancement nodes, eq. (11).
    zeta : {"logistic", "softplus"}
        Their transformation :math:`\\zeta`.
    theta_C : ndarray, shape (n, d)
    theta_U : ndarray, shape (m, d)
        Modification weights of eq. (22).
    x0, g, xd0 : array_like, shape (d,)
    tau : float
        Default start, goal, start velocity and duration of a rollout.
    """

    def __init__(
        self,
        base: DMP,
        W_e: np.ndarray,
        beta_e: np.ndarray,
        zeta: Zeta | str,
        theta_C: np.ndarray,
        theta_U: np.ndarray,
        x0,
        g,
        tau: float,
        xd0,
    ) -> None:
        self.base = base
        self.W_e, self.beta_e = W_e, beta_e
        self.zeta = check_choice(zeta, "zeta", Zeta)
        self.theta_C, self.theta_U = theta_C, theta_U
        self.x0_, self.g_, self.tau_, self.xd0_ = np.asarray(x0), np.asarray(g), float(tau), np.asarray(xd0)

    # The transformation system and the original skill are the base DMP's.
    K = property(lambda self: self.base.K, doc="Stiffness of eq. (1), the base DMP's.")
    D = property(lambda self: self.base.D, doc="Damping of eq. (1), the base DMP's.")
    o = property(lambda self: self.base.o, doc="Decay rate of eq. (3), the base DMP's.")
    scaling = property(lambda self: self.base.scaling, doc="Forcing-term scaling, the base DMP's.")
    degenerate_ = property(lambda self: self.base.degenerate_, doc="Unscaled dimensions, the base DMP's.")
    reference_ = property(lambda self: self.base.reference_, doc="Demonstrated g - x0, the base DMP's.")
    n_dims_ = property(lambda self: self.base.n_dims_, doc="Number of dimensions d.")
    weights_ = property(lambda self: self.base.weights_, doc=":math:`\\theta` of the base DMP, (n, d).")

    @property
    def n_nodes(self) -> int:
        """Number of enhancement nodes ``m`` (the ``m`` of ``IDMP.at(m)``)."""
        return self.W_e.shape[1]

    def forcing(self, s: np.ndarray) -> np.ndarray:
        """Grown forcing term :math:`f^N(s)` of eq. (22), shape (T, d)."""
        phi = self.base.kernels(s)
        Psi = normalized_features(phi, s)
        eta = enhancement_nodes(phi, self.W_e, self.beta_e, self.zeta)
        gamma, upsilon = incremental_features(phi.sum(axis=1), s, eta)
        return grown_forcing(Psi @ self.base.weights_, Psi, gamma, upsilon, self.theta_C, self.theta_U)

    def save(self, path: str | os.PathLike) -> None:
        """Write the state and its base DMP to exactly ``path``, one portable ``.npz`` file."""
        params, arrays = self.base.get_state(prefix="dmp.")
        arrays.update(
            W_e=self.W_e,
            beta_e=self.beta_e,
            theta_C=self.theta_C,
            theta_U=self.theta_U,
            x0=self.x0_,
            g=self.g_,
            xd0=self.xd0_,
        )
        state = {"zeta": self.zeta, "tau": self.tau_}
        persistence.save(path, FORMAT, {"dmp": params, "state": state}, arrays)


def _read(meta: dict, arrays) -> TransitionState:
    return TransitionState(
        DMP.from_state(meta["dmp"], arrays, prefix="dmp."),
        arrays["W_e"],
        arrays["beta_e"],
        meta["state"]["zeta"],
        arrays["theta_C"],
        arrays["theta_U"],
        x0=arrays["x0"],
        g=arrays["g"],
        tau=meta["state"]["tau"],
        xd0=arrays["xd0"],
    )


FORMAT = persistence.register_format(persistence.Format("idmp.TransitionState", 1), _read)
