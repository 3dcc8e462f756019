r"""Joint-space tracking controllers: PD, computed torque, adaptive NN, incremental adaptive NN.

Plant (31): :math:`M(q)\ddot q + C(q,\dot q)\dot q + G(q) = \tau + \tau_e`.  The NN controllers
run the consistent form of the paper's law (32) and update (44), with its sign slips removed:

.. math::

    e = q_d - q, \qquad \alpha = \dot q_d + \Lambda e \;(\Lambda > \kappa), \qquad \delta = \alpha - \dot q,

    \tau = \hat M(q_d)\dot\alpha + \hat C(q_d,\dot q_d)\alpha + \hat G(q_d) + K_\tau \delta + F(e)
           - \hat\tau_e + \hat W^T S(z) + \tau_r,                                          \tag{32}

    \dot{\hat W} = \Gamma_s\big(S(z)\,\delta^T - K_s \hat W\big),                             \tag{44}

with :math:`\hat M, \hat C, \hat G` of a nominal model, :math:`F` the barrier feedback (43) of
:mod:`idmp.control.envelope`, :math:`\tau_r = u \tanh(u\delta/\varpi)` the robust term of (47) and
:math:`z = (q_d, \dot q_d)` the plan.  ``docs/controller.md`` derives the closed loop and the
Lyapunov bound (34)-(50), lists where the paper's printed equations slip, and describes the
discrete implementation (explicit Euler at 1 kHz, :math:`\hat W = c\,U` for an exact O(1) leakage,
``F`` clipped at ``xi_max``).

Layout: a functional core (``*_torque`` functions and :func:`nn_step`, compiled when numba is present)
and thin classes that precompute the plan terms in :meth:`Controller.prepare` and expose
:meth:`Controller.torque` to the simulation loop.
"""

from __future__ import annotations

import enum
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

from idmp.control._jit import maybe_njit, specialised
from idmp.control.envelope import Envelope, barrier_core
from idmp.control.gains import NNGains
from idmp.control.kernels import CompiledLaw, LawKind
from idmp.control.plan_arrays import active_features, pack_plan_terms
from idmp.control.rbf import IncrementalRBF
from idmp.errors import ParameterError


class ControllerKind(enum.StrEnum):
    """The controllers of this module, by the name :func:`make_controller` takes."""

    pd = "pd"
    computed_torque = "computed_torque"
    adaptive_nn = "adaptive_nn"
    incremental_nn = "incremental_nn"


class DynamicsModel(Protocol):
    """What a controller needs from a (nominal) rigid-body model."""

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """``M(q) qdd + C(q, qd) qd + G(q)``."""

    def terms(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``M, C, G`` along a trajectory: (T, n), (T, n) -> (T, n, n), (T, n, n), (T, n)."""


@dataclass(frozen=True)
class Plan:
    """A desired joint trajectory sampled at the control rate.

    Attributes
    ----------
    t : ndarray (T,)
        Sample times (s), uniformly spaced.
    q, qd, qdd : ndarray (T, n)
        ``q_d``, ``q_d'``, ``q_d''``.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    @property
    def dt(self) -> float:
        """Control period."""
        return float(self.t[1] - self.t[0])

    @property
    def z(self) -> np.ndarray:
        """NN input along the plan, ``z = (q_d, q_d')``, (T, 2n)."""
        return np.hstack([self.q, self.qd])


# ----------------------------------------------------------------------------- functional core


def pd_torque(e: np.ndarray, ed: np.ndarray, kp: np.ndarray, kd: np.ndarray, g_ff: np.ndarray) -> np.ndarray:
    """PD with feed-forward gravity: ``tau = Kp e + Kd e' + G^(q_d)``."""
    return kp * e + kd * ed + g_ff


def computed_torque(
    model: DynamicsModel,
    q: np.ndarray,
    qd: np.ndarray,
    qdd_d: np.ndarray,
    e: np.ndarray,
    ed: np.ndarray,
    kp: np.ndarray,
    kd: np.ndarray,
) -> np.ndarray:
    """Computed torque on the nominal model: ``tau = M^(q)(q_d'' + Kd e' + Kp e) + C^(q,q')q' + G^(q)``."""
    return model.inverse_dynamics(q, qd, qdd_d + kd * ed + kp * e)


def weight_rate(S: np.ndarray, delta: np.ndarray, W: np.ndarray, gamma: float, k_s: float) -> np.ndarray:
    """Update law (44), consistent form: ``W' = Gamma_s (S delta^T - K_s W)``, W of shape (N, n)."""
    return gamma * (np.outer(S, delta) - k_s * W)


def _nn_step(
    k: int,
    q: np.ndarray,
    qd: np.ndarray,
    tau_e_hat: np.ndarray,
    P: np.ndarray,
    SI: np.ndarray,
    SV: np.ndarray,
    U: np.ndarray,
    c: np.ndarray,
    p: np.ndarray,
) -> np.ndarray:
    """One step of law (32) with update (44) (explicit Euler); returns ``tau``.

    ``P`` is :func:`pack_plan_terms` and ``SI, SV`` are :func:`active_features`, indexed by the step
    ``k``; ``p = [Lambda (n), K_tau (n), u (n), k_b, xi_max, varpi, Gamma_s dt, K_s]``.

    The weights are stored as ``W = c[0] U`` (``U`` has one extra scratch row).  The leakage
    ``-Gamma_s K_s W`` of (44) acts on every weight every step; folding it into the scalar ``c`` makes
    it O(1) instead of O(N), so a step only touches the few centres that are active:
    ``W+ = (1 - Gamma_s dt K_s) W + Gamma_s dt S delta^T`` is
    ``c+ = (1 - Gamma_s dt K_s) c``, ``U+ = U + Gamma_s dt S delta^T / c+``.  Updates ``U, c`` in place.
    Written for numba and numpy alike.
    """
    n = q.shape[0]
    lam, k_tau, u = p[0:n], p[n : 2 * n], p[2 * n : 3 * n]
    k_b, xi_max, varpi, gdt, k_s = p[3 * n], p[3 * n + 1], p[3 * n + 2], p[3 * n + 3], p[3 * n + 4]
    row = P[k]
    nn2 = n * n
    q_d, qd_d, qdd_d = row[0:n], row[n : 2 * n], row[2 * n : 3 * n]
    M = row[3 * n : 3 * n + nn2].reshape((n, n))
    C = row[3 * n + nn2 : 3 * n + 2 * nn2].reshape((n, n))
    o = 3 * n + 2 * nn2
    G, lower, upper = row[o : o + n], row[o + n : o + 2 * n], row[o + 2 * n : o + 3 * n]
    e = q_d - q
    alpha = qd_d + lam * e
    delta = alpha - qd
    alpha_dot = qdd_d + lam * (qd_d - qd)
    idx, s = SI[k], SV[k]
    Ua = U[idx]
    # products as sums, not BLAS: a BLAS call per step leaves OpenBLAS threads spinning on the other
    # core, which costs more than these 3x3 and K x 3 products
    tau = (
        (M * alpha_dot).sum(axis=1)
        + (C * alpha).sum(axis=1)
        + G
        + k_tau * delta
        + barrier_core(e, lower, upper, k_b, xi_max)
        - tau_e_hat
        + u * np.tanh(u * delta / varpi)
        + c[0] * (s.reshape((-1, 1)) * Ua).sum(axis=0)
    )
    c[0] *= 1.0 - gdt * k_s
    U[idx] = Ua + np.outer(s, delta) * (gdt / c[0])
    return tau


nn_step = maybe_njit(_nn_step)
"""Compiled :func:`_nn_step` (same source; plain numpy without numba)."""


# ----------------------------------------------------------------------------- classes


class Controller(ABC):
    """Interface the simulation loop uses.

    ``prepare(plan, model)`` once per run (precomputes everything that depends on the plan only),
    then ``torque(k, q, qd, tau_e_hat)`` at every step ``k``, then ``finish()``.
    """

    name = "controller"
    envelope: Envelope | None = None

    def prepare(self, plan: Plan, model: DynamicsModel) -> None:
        """Precompute plan-dependent terms."""
        self.plan = plan
        self.model = model

    @abstractmethod
    def torque(self, k: int, q: np.ndarray, qd: np.ndarray, tau_e_hat: np.ndarray) -> np.ndarray:
        """Joint torque command at step ``k``."""

    def finish(self) -> None:  # noqa: B027  (an optional hook: most controllers have nothing to publish)
        """Called after the last step (learning controllers publish their state here)."""

    def compiled_law(self) -> CompiledLaw | None:
        """After :meth:`prepare`: the law as a compiled kernel and its arrays, or ``None``.

        The kernel (of :mod:`idmp.control.kernels`) is for a loop that fuses it with the plant's I/O,
        bit for bit :meth:`torque`; ``None`` where :meth:`torque` must be called (e.g. a subclass's own
        law, or without numba).
        """
        return None


class PDController(Controller):
    """PD on the joint error with nominal gravity feed-forward.

    Parameters
    ----------
    kp : float or (n,)
        Stiffness (N m/rad). Default 3.0 (= ``K_tau Lambda`` of the NN controllers' defaults).
    kd : float or (n,)
        Damping (N m s/rad). Default 0.1 (= ``K_tau``).
    gravity_compensation : bool
        Add ``G^(q_d)`` of the nominal model. Default True (without it PD fights gravity alone).
    """

    name = ControllerKind.pd.value

    def __init__(self, kp: ArrayLike = 3.0, kd: ArrayLike = 0.1, gravity_compensation: bool = True):
        self.kp = np.asarray(kp, dtype=float)
        self.kd = np.asarray(kd, dtype=float)
        self.gravity_compensation = gravity_compensation

    def prepare(self, plan: Plan, model: DynamicsModel) -> None:
        """Keep the plan and the model; the nominal gravity ``G^(q_d)`` along the plan (or zeros)."""
        super().prepare(plan, model)
        n = plan.q.shape[1]
        self._g = model.terms(plan.q, plan.qd)[2] if self.gravity_compensation else np.zeros((len(plan.t), n))

    def torque(self, k, q, qd, tau_e_hat):
        """:func:`pd_torque` on the error to the plan's step ``k``, minus ``tau^_e``.

        Parameters
        ----------
        k : int
            The step: the row of the plan.
        q, qd : ndarray (n,)
            The measured joint angles and velocities.
        tau_e_hat : ndarray (n,)
            The estimated external torque, subtracted.

        Returns
        -------
        ndarray (n,)
            ``Kp e + Kd e' + G^(q_d) - tau^_e``, ``e = q_d - q``.
        """
        return pd_torque(self.plan.q[k] - q, self.plan.qd[k] - qd, self.kp, self.kd, self._g[k]) - tau_e_hat

    def compiled_law(self) -> CompiledLaw | None:
        """``CompiledLaw(LawKind.pd, (D, g))``: the PD law with its feed-forward.

        ``D = [q_d, q_d', G^(q_d)]`` (T, 3n), ``g = [Kp, Kd]`` (2n); ``None`` for a subclass whose
        :meth:`torque` is its own.
        """
        if type(self).torque is not PDController.torque:  # a subclass with a law of its own
            return None
        n = self.plan.q.shape[1]
        D = np.ascontiguousarray(np.hstack([self.plan.q, self.plan.qd, self._g]), dtype=float)
        g = np.concatenate([np.broadcast_to(self.kp, (n,)), np.broadcast_to(self.kd, (n,))]).astype(float)
        return CompiledLaw(LawKind.pd, (D, g))


class ComputedTorqueController(Controller):
    """Computed torque on the nominal model, evaluated at the measured state every step.

    :func:`computed_torque` minus ``tau^_e``; a loop that can call the model's inverse dynamics itself
    fuses the rest (:meth:`compiled_law`, the acceleration command) and calls :meth:`torque` otherwise.

    Parameters
    ----------
    kp : float or (n,)
        ``omega_n^2`` (1/s^2). Default 2500 (omega_n = 50 rad/s).
    kd : float or (n,)
        ``2 zeta omega_n`` (1/s). Default 100 (critically damped).
    """

    name = ControllerKind.computed_torque.value

    def __init__(self, kp: ArrayLike = 2500.0, kd: ArrayLike = 100.0):
        self.kp = np.asarray(kp, dtype=float)
        self.kd = np.asarray(kd, dtype=float)

    def torque(self, k, q, qd, tau_e_hat):
        """:func:`computed_torque` at the measured ``q, qd`` for the plan's step ``k``, minus ``tau^_e``.

        Parameters and result as :meth:`PDController.torque`; the nominal model's inverse dynamics
        are evaluated here, every call.
        """
        plan = self.plan
        return (
            computed_torque(self.model, q, qd, plan.qdd[k], plan.q[k] - q, plan.qd[k] - qd, self.kp, self.kd)
            - tau_e_hat
        )

    def compiled_law(self) -> CompiledLaw | None:
        """``CompiledLaw(LawKind.ct, (D, g))``: the acceleration command of computed torque.

        ``D = [q_d, q_d', q_d'']`` (T, 3n), ``g = [Kp, Kd]`` (2n): the command of
        :func:`~idmp.control.kernels.ct_command`, for ``self.model``'s inverse dynamics.
        """
        if type(self).torque is not ComputedTorqueController.torque:  # a subclass with a law of its own
            return None
        n = self.plan.q.shape[1]
        D = np.ascontiguousarray(np.hstack([self.plan.q, self.plan.qd, self.plan.qdd]), dtype=float)
        g = np.concatenate([np.broadcast_to(self.kp, (n,)), np.broadcast_to(self.kd, (n,))]).astype(float)
        return CompiledLaw(LawKind.ct, (D, g))


class AdaptiveNNController(Controller):
    """Adaptive NN control (32)/(44) with a *fixed* set of centres (baseline).

    Without ``network`` the centres are a lattice of ``n_lattice`` points per input dimension over the
    first plan's range of ``z`` (padded by one width), built once and never changed.

    Parameters
    ----------
    envelope : Envelope
        Performance envelope (its ``kappa`` must be below ``Lambda``).
    gains : NNGains
        Gains (see :class:`NNGains` for defaults).
    network : IncrementalRBF, optional
        Initial network (centres and weights), e.g. learned on a previous skill.  It is updated in
        place by learning; ``self.network`` after a run holds the learned weights.
    n_lattice : int
        Lattice points per dimension when no network is given. Default 3 (729 centres for 6-D ``z``).
    """

    name = ControllerKind.adaptive_nn.value

    def __init__(
        self,
        envelope: Envelope | None = None,
        gains: NNGains | None = None,
        network: IncrementalRBF | None = None,
        n_lattice: int = 3,
    ) -> None:
        self.envelope = envelope or Envelope()
        self.gains = gains or NNGains()
        if np.any(np.asarray(self.gains.Lambda) <= self.envelope.kappa):
            raise ParameterError(
                "Lambda must exceed the envelope decay rate kappa (k_c = Lambda - kappa > 0 in (39)), got "
                f"Lambda={self.gains.Lambda!r}, kappa={self.envelope.kappa!r}"
            )
        self.network = network
        self.n_lattice = n_lattice

    def _make_network(self, plan: Plan) -> IncrementalRBF:
        z = plan.z
        w = np.asarray(self.gains.widths, dtype=float)
        axes = [np.linspace(lo, hi, self.n_lattice) for lo, hi in zip(z.min(0) - w, z.max(0) + w)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, z.shape[1])
        spacing = np.array([a[1] - a[0] if len(a) > 1 else wi for a, wi in zip(axes, w)])
        return IncrementalRBF(np.maximum(spacing, w), plan.q.shape[1], self.gains.add_radius, grid)

    def _update_centres(self, plan: Plan) -> None:
        if self.network is None:
            self.network = self._make_network(plan)

    def prepare(self, plan: Plan, model: DynamicsModel) -> None:
        """Everything of law (32) and update (44) that depends on the plan only.

        The centres (made, or grown, for the plan), the nominal terms ``M^, C^, G^`` and the envelope's
        bounds packed per step (:func:`pack_plan_terms`), the active features of each step
        (:func:`active_features`), the adaptation rate ``Gamma_s`` (divided by the mean feature energy
        if ``gains.normalise_gamma``), the weight store ``W = c U`` from ``self.network``, and
        :func:`nn_step` compiled for these arrays.
        """
        super().prepare(plan, model)
        self._update_centres(plan)
        n = plan.q.shape[1]
        g = self.gains
        M, C, G = model.terms(plan.q, plan.qd)
        lo, up = self.envelope.bounds(plan.t - plan.t[0])
        shape = plan.q.shape
        self._P = pack_plan_terms(
            plan.q, plan.qd, plan.qdd, M, C, G, np.broadcast_to(lo, shape), np.broadcast_to(up, shape)
        )
        S = self.network.features(plan.z)
        self._SI, self._SV = active_features(S, g.s_min)
        self._SN = (self._SI < self.network.n_centres).sum(axis=1)  # active centres per step
        energy = float(np.mean(np.sum(S**2, axis=1))) if g.normalise_gamma else 1.0
        self.gamma_s = g.gamma / max(energy, 1e-12)
        vec = lambda a: np.broadcast_to(np.asarray(a, dtype=float), (n,))  # noqa: E731
        self._p = np.concatenate(
            [
                vec(g.Lambda),
                vec(g.K_tau),
                vec(g.robust_u),
                [g.k_b, g.xi_max, g.robust_varpi, self.gamma_s * plan.dt, g.k_s],
            ]
        )
        self._U = np.vstack([self.network.weights, np.zeros((1, n))])  # + scratch row
        self._c = np.ones(1)
        # compile (numba) outside the control loop, on throw-away copies of the weights
        self._step = specialised(
            nn_step,
            0,
            np.zeros(n),
            np.zeros(n),
            np.zeros(n),
            self._P,
            self._SI,
            self._SV,
            self._U.copy(),
            self._c.copy(),
            self._p,
        )

    def finish(self) -> None:
        """Write the learned weights ``W = c U`` back to ``self.network``."""
        if getattr(self, "_U", None) is not None:
            self.network.weights = self._c[0] * self._U[:-1]
            self._U = np.vstack([self.network.weights, np.zeros((1, self._U.shape[1]))])
            self._c[0] = 1.0

    def torque(self, k, q, qd, tau_e_hat):
        """One step of law (32) with update (44): :func:`nn_step` at the plan's step ``k``.

        Parameters and result as :meth:`PDController.torque`.  Updates the weight store in place;
        :meth:`finish` writes it back to ``self.network``.
        """
        f64 = np.float64  # the specialised kernel takes exactly C-contiguous float64 vectors
        return self._step(
            int(k),
            np.ascontiguousarray(q, f64),
            np.ascontiguousarray(qd, f64),
            np.ascontiguousarray(tau_e_hat, f64),
            self._P,
            self._SI,
            self._SV,
            self._U,
            self._c,
            self._p,
        )

    def compiled_law(self) -> CompiledLaw | None:
        """``CompiledLaw(LawKind.nn, (P, SI, SN, SV, U, c, p))``: :func:`nn_step`'s arrays.

        The arrays :meth:`prepare` made, ``SN`` (the number of active centres of each step) among them;
        the loop updates the weight store ``U, c`` in place.  ``None`` for a subclass whose :meth:`torque`
        is its own.
        """
        if type(self).torque is not AdaptiveNNController.torque:  # a subclass with a law of its own
            return None
        return CompiledLaw(LawKind.nn, (self._P, self._SI, self._SN, self._SV, self._U, self._c, self._p))


class IncrementalNNController(AdaptiveNNController):
    """Incremental adaptive NN: before each plan, centres are added where it leaves the covered region.

    Weights learned on earlier plans are kept (``W = [W_ori | W_ex]``); pass the previous skill's
    ``network`` to start from them.  Parameters as :class:`AdaptiveNNController` (``n_lattice`` unused).
    """

    name = ControllerKind.incremental_nn.value

    def _update_centres(self, plan: Plan) -> None:
        if self.network is None:
            self.network = IncrementalRBF(self.gains.widths, plan.q.shape[1], self.gains.add_radius)
        self.network.extend(plan.z)


#: The controller class of every :class:`ControllerKind`.
CONTROLLERS: dict[ControllerKind, type[Controller]] = {
    ControllerKind(c.name): c
    for c in (PDController, ComputedTorqueController, AdaptiveNNController, IncrementalNNController)
}


def make_controller(
    name: ControllerKind | str,
    *,
    envelope: dict | None = None,
    gains: dict | None = None,
    network: IncrementalRBF | None = None,
    **params,
) -> Controller:
    """Build a controller from plain configuration values (dicts of numbers, e.g. from a config file).

    Parameters
    ----------
    name : ControllerKind or {"pd", "computed_torque", "adaptive_nn", "incremental_nn"}
    envelope : dict, optional
        :class:`~idmp.control.envelope.Envelope` fields (NN controllers).
    gains : dict, optional
        :class:`NNGains` fields (NN controllers).
    network : IncrementalRBF, optional
        Network learned on a previous skill (NN controllers).
    **params
        Constructor arguments of PD (``kp, kd, gravity_compensation``), computed torque (``kp, kd``)
        or the fixed-centre NN (``n_lattice``).
    """
    try:
        cls = CONTROLLERS[ControllerKind(name)]
    except ValueError:
        choices = ", ".join(kind.value for kind in ControllerKind)
        raise ParameterError(f"unknown controller {name!r}; choose from {choices}") from None
    if issubclass(cls, AdaptiveNNController):
        return cls(Envelope(**(envelope or {})), NNGains(**(gains or {})), network, **params)
    return cls(**params)
