"""Dynamical Movement Primitive, eqs. (1)-(5) of the paper, with the sign of (5) corrected.

The transformation system, eq. (1) (with the scaling choices of :mod:`idmp.scaling`),

.. math::

    \\tau \\dot v = K (g - x) - D v + P(s) + S f(s), \\qquad \\tau \\dot x = v,
    \\qquad f(s) = \\theta^T \\Psi(s),

is driven by the phase of eq. (3) and the normalised kernels of eq. (2); :class:`~idmp.Primitive`
integrates it, and this module learns :math:`\\theta`. Since
:math:`v = \\tau \\dot x`, :math:`\\tau \\dot v = \\tau^2 \\ddot x`, and solving (1) for
:math:`f` gives the target of eq. (5) with the damping term's sign corrected (the paper prints
:math:`- D v`):

.. math:: f^{tar} = S^{-1} \\left(\\tau^2 \\ddot x - K (g - x) + D \\tau \\dot x - P(s)\\right).

:math:`\\theta` minimises eq. (4), the squared error to :math:`f^{tar}` over all samples of all
demonstrations, by linear least squares.
"""

from __future__ import annotations

import os

import numpy as np

from . import basis, persistence, scaling
from .basis import Placement
from .errors import ParameterError
from .phase import phase
from .primitive import Primitive
from .scaling import Scaling
from .validation import Demo, check_choice, check_count, check_demos, check_positive


def forcing_target(
    demo: Demo, s: np.ndarray, gain: np.ndarray, extra: np.ndarray, tau: float, K: float, D: float
) -> np.ndarray:
    """Target forcing term of one demonstration, eq. (5) with the sign corrected.

    .. math:: f^{tar} = S^{-1} \\left(\\tau^2 \\ddot x - K (g - x) + D \\tau \\dot x - P(s)\\right)

    Velocities and accelerations not given with the demonstration are taken by second-order
    central differences (:func:`numpy.gradient`).
    """
    xd = np.gradient(demo.x, demo.t, axis=0, edge_order=2) if demo.xd is None else demo.xd
    xdd = np.gradient(xd, demo.t, axis=0, edge_order=2) if demo.xdd is None else demo.xdd
    g = demo.x[-1]
    rhs = tau**2 * xdd - K * (g - demo.x) + D * tau * xd - extra
    return np.linalg.solve(gain, rhs.T).T


def start_velocity(demo: Demo) -> np.ndarray:
    """Velocity at the first sample: the given one, else a second-order one-sided difference."""
    if demo.xd is not None:
        return demo.xd[0]
    return np.gradient(demo.x[:3], demo.t[:3], axis=0, edge_order=2)[0]


@persistence.register_kind
class DMP(Primitive):
    """Discrete Dynamical Movement Primitive in any number of dimensions.

    Parameters
    ----------
    n_kernels : int
        Number of Gaussian kernels :math:`n` of eq. (2).
    K, D : float
        Stiffness and damping of eq. (1); the default is critically damped (:math:`D^2 = 4K`).
    o : float
        Decay rate of the canonical system, eq. (3); the default ends the movement at
        :math:`s(\\tau) = e^{-4.6} \\approx 0.01`.
    placement : {"time", "random"}
        Kernel centres evenly spaced in time (default), or random centres and widths as the
        paper's experiment 1 uses (seeded by ``seed``).
    overlap : float
        Height at which neighbouring kernels cross, in (0, 1); sets the widths.
    scaling : {"diagonal", "none", "rotation"}
        How the forcing term follows a new start and goal; see :mod:`idmp.scaling`.
    degenerate_tol : float
        A dimension whose demonstrated ``|g - x0|`` is at most this fraction of its range is not
        scaled (``"diagonal"``) and a :class:`~idmp.scaling.DegenerateGoalWarning` is issued.
    seed : int
        Seed of the random kernel placement.
    centres, widths : array_like, optional
        Explicit kernel centres (phase) and widths; override ``placement``.

    Attributes
    ----------
    centres_, widths_ : ndarray, shape (n,)
    weights_ : ndarray, shape (n, d)
        :math:`\\theta` of eq. (1), one column per dimension.
    x0_, g_, xd0_ : ndarray, shape (d,)
        Start, goal and start velocity of the demonstration(s) (their mean for several).
    tau_ : float
        Duration of the demonstration(s) (their mean), seconds.
    degenerate_ : ndarray of bool, shape (d,)
        Dimensions not scaled by ``g - x0`` (see ``degenerate_tol``).
    reference_ : ndarray, shape (d,)
        Demonstrated :math:`g - x_0`, origin of the ``"rotation"`` scaling.
    """

    def __init__(
        self,
        n_kernels: int = 20,
        *,
        K: float = 156.25,
        D: float = 25.0,
        o: float = 4.6,
        placement: Placement | str = Placement.time,
        overlap: float = 0.5,
        scaling: Scaling | str = Scaling.diagonal,
        degenerate_tol: float = 1e-2,
        seed: int = 0,
        centres=None,
        widths=None,
    ) -> None:
        self.n_kernels = check_count(n_kernels, "n_kernels")
        self.K = check_positive(K, "K")
        self.D = check_positive(D, "D")
        self.o = check_positive(o, "o")
        self.placement = check_choice(placement, "placement", Placement)
        self.overlap = float(overlap)
        if not 0.0 < self.overlap < 1.0:
            raise ParameterError(f"overlap must lie in (0, 1), got {overlap!r}")
        self.scaling = check_choice(scaling, "scaling", Scaling)
        self.degenerate_tol = float(degenerate_tol)
        self.seed = int(seed)
        self.centres = None if centres is None else np.asarray(centres, dtype=float)
        self.widths = None if widths is None else np.asarray(widths, dtype=float)
        if (self.centres is None) != (self.widths is None):
            raise ParameterError("give both centres and widths, or neither")
        shape = (self.n_kernels,)
        if self.centres is not None and (self.centres.shape != shape or self.widths.shape != shape):
            raise ParameterError(
                f"centres and widths must both have shape {shape}, "
                f"got {self.centres.shape} and {self.widths.shape}"
            )

    # -- kernels and forcing term -------------------------------------------------------------
    def _place_kernels(self) -> None:
        if self.centres is not None:
            self.centres_, self.widths_ = self.centres.copy(), self.widths.copy()
        elif self.placement == Placement.random:
            rng = np.random.default_rng(self.seed)
            self.centres_, self.widths_ = basis.random_kernels(self.n_kernels, self.o, self.overlap, rng)
        else:
            self.centres_ = basis.kernel_centres(self.n_kernels, self.o)
            self.widths_ = basis.kernel_widths(self.centres_, self.overlap)

    def kernels(self, s: np.ndarray) -> np.ndarray:
        """Raw kernel activations :math:`\\Phi(s)`, shape (T, n), eq. (2)."""
        return basis.kernel_activations(s, self.centres_, self.widths_)

    def features(self, s: np.ndarray) -> np.ndarray:
        """Design matrix of the forcing term; here the normalised kernels :math:`\\Psi(s)`, eq. (2)."""
        return basis.normalized_features(self.kernels(s), s)

    def forcing(self, s: np.ndarray) -> np.ndarray:
        """Forcing term :math:`f(s) = \\theta^T \\Psi(s)`, shape (T, d)."""
        return self.features(s) @ self.weights_

    def _solve(self, features: np.ndarray, target: np.ndarray, s: np.ndarray) -> np.ndarray:
        return np.linalg.lstsq(features, target, rcond=None)[0]

    # -- learning ------------------------------------------------------------------------------
    def targets(self, demos: list[Demo]) -> tuple[np.ndarray, np.ndarray]:
        """Phases and forcing targets, eq. (5), of validated demonstrations, stacked over all samples."""
        phases, targets = [], []
        for demo in demos:
            tau = demo.t[-1]
            s = phase(demo.t, tau, self.o)
            x0, g = demo.x[0], demo.x[-1]
            extra = scaling.goal_term(self.scaling, x0, g, self.K, s)
            targets.append(forcing_target(demo, s, self.gain(x0, g), extra, tau, self.K, self.D))
            phases.append(s)
        return np.concatenate(phases), np.concatenate(targets)

    def fit(self, t, x, xd=None, xdd=None) -> DMP:
        """Learn :math:`\\theta` from one or several demonstrations, eq. (4).

        Parameters
        ----------
        t : array_like, shape (T,), or a list of them
            Sample times of each demonstration (strictly increasing; need not start at 0).
        x : array_like, shape (T, d) or (T,), or a list of them
            Positions.
        xd, xdd : optional, like ``x``
            Velocities and accelerations, if known; otherwise taken by finite differences.
        """
        demos = check_demos(t, x, xd, xdd)
        starts = np.stack([d.x[0] for d in demos])
        goals = np.stack([d.x[-1] for d in demos])
        ranges = np.stack([np.ptp(d.x, axis=0) for d in demos])
        tol = self.degenerate_tol
        self.degenerate_ = scaling.degenerate_dimensions(self.scaling, starts, goals, ranges, tol)
        scaling.warn_degenerate(self.degenerate_, self.degenerate_tol)
        self.x0_, self.g_ = starts.mean(axis=0), goals.mean(axis=0)
        self.reference_ = self.g_ - self.x0_
        self.tau_ = float(np.mean([d.t[-1] for d in demos]))
        self.xd0_ = np.mean([start_velocity(d) for d in demos], axis=0)
        self._place_kernels()
        s, target = self.targets(demos)
        self.weights_ = self._solve(self.features(s), target, s)
        self.n_dims_ = self.x0_.size
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "weights_"):
            raise ValueError(f"this {type(self).__name__} is not fitted yet: call fit(t, x) first")

    # -- persistence -----------------------------------------------------------------------------
    _PARAMS = ("n_kernels", "K", "D", "o", "placement", "overlap", "scaling", "degenerate_tol", "seed")
    _FITTED = ("centres_", "widths_", "weights_", "x0_", "g_", "xd0_", "degenerate_", "reference_")

    def get_state(self, prefix: str = "") -> tuple[dict, dict]:
        """Parameters (JSON-able, with ``kind``, the class name) and arrays, for saving.

        Explicit ``centres`` and ``widths`` are saved as arrays of those names, so that a loaded
        model refits with the same kernels.
        """
        self._check_fitted()
        params = {name: getattr(self, name) for name in self._PARAMS}
        params.update(kind=type(self).__name__, tau_=self.tau_)
        arrays = {prefix + name: np.asarray(getattr(self, name)) for name in self._FITTED}
        if self.centres is not None:
            arrays.update({prefix + "centres": self.centres, prefix + "widths": self.widths})
        return params, arrays

    @classmethod
    def from_state(cls, params: dict, arrays, prefix: str = "") -> DMP:
        """Inverse of :meth:`get_state`: a fitted model of the kind ``params["kind"]`` names."""
        kind = persistence.kind_class(params["kind"], DMP)
        explicit = {name: arrays.get(prefix + name) for name in ("centres", "widths")}
        obj = kind(**{k: v for k, v in params.items() if k in kind._PARAMS}, **explicit)
        for name in kind._FITTED:
            setattr(obj, name, np.array(arrays[prefix + name]))
        obj.tau_ = float(params["tau_"])
        obj.n_dims_ = obj.x0_.size
        return obj

    def save(self, path: str | os.PathLike) -> None:
        """Write the fitted model to exactly ``path``: one portable ``.npz`` (arrays, JSON metadata)."""
        params, arrays = self.get_state()
        persistence.save(path, FORMAT, {"dmp": params}, arrays)


FORMAT = persistence.register_format(
    persistence.Format("idmp.DMP", 1), lambda meta, arrays: DMP.from_state(meta["dmp"], arrays)
)
