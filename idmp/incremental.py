"""Incremental DMP (IDMP), eqs. (23)-(30) and Algorithm 1 of the paper.

A fitted :class:`~idmp.DMP` is grown towards a new trajectory by adding *enhancement nodes*, one
per increment; the forcing term of a state with ``m`` nodes is eq. (22) of
:mod:`idmp.transition`,

.. math:: f^N = \\theta^T\\Psi + (1/\\Gamma - 1)\\left(\\theta_C^T \\Psi - \\theta_U^T \\Upsilon\\right),

whose first term is the original skill, untouched. The modification weights solve, in the least
squares sense, :math:`[\\Psi \\,|\\, -\\Upsilon] [\\theta_C; \\theta_U] = Y` with
:math:`Y = \\Delta f\\, \\Gamma / (1 - \\Gamma)` and :math:`\\Delta f = f^{N,tar} - f`: that is
eq. (24), Lemma 1 with :math:`A = \\Psi`, :math:`a = -\\Upsilon` (the paper's
:math:`c = \\Psi^+\\Psi\\Upsilon - \\Upsilon` means :math:`\\Psi\\Psi^+\\Upsilon - \\Upsilon`).

Adding node :math:`m+1` changes :math:`\\sum_j \\eta_j`, hence :math:`\\Gamma`, :math:`Y` and every
column of :math:`\\Upsilon`: growth is not a pure column append. :math:`\\Psi^+` is computed once
and Lemma 1 is applied with the whole current :math:`\\Upsilon` block at every increment, which
equals ``lstsq([Psi | -Upsilon], Y)`` to round-off.

Every transition state :math:`m = 0, \\dots, M` stays recoverable (:meth:`IDMP.at`); ``m = 0`` is
the original DMP itself. Multi-style learning (eqs. 25-29) shares the nodes, :math:`\\Upsilon^c`
and :math:`\\Gamma^c` between styles and solves for all of them at once, one right-hand side per
style; eq. (30) interpolates their weights (:meth:`IDMP.interpolate`).

The growth equations build on the normalised kernels :math:`\\Psi` of eq. (2) and the weights
:math:`\\theta` of a plain DMP, so a :class:`~idmp.DMPPlus` (truncated kernels, a slope and a bias
each) is not grown.
"""

from __future__ import annotations

import enum
import os

import numpy as np
from threadpoolctl import ThreadpoolController
from tqdm.auto import tqdm

from . import persistence
from .added_style import add_style
from .basis import normalized_features
from .dmp import DMP, start_velocity
from .dmp_plus import DMPPlus
from .errors import ParameterError
from .greville import LstsqAppend, solve_appended
from .phase import phase
from .primitive import PreparedRollout, Primitive
from .transition import TransitionState, Zeta, enhancement_nodes, grown_forcing, incremental_features
from .validation import Demo, check_choice, check_count, check_demos, check_positive

_blas_controller: ThreadpoolController | None = None
_NODES_PER_DRAW = 10  # growth draws nodes this many at a time (at most this many unused if it stops)


def _single_threaded_blas():
    """``threadpool_limits(limits=1, user_api="blas")``, scanning the loaded libraries only once.

    Making a :class:`~threadpoolctl.ThreadpoolController` inspects every shared library of the
    process (as long as several increments' Lemma 1 updates); the BLAS libraries it finds,
    numpy's and scipy's, are loaded by importing this package, so one scan serves every growth.
    """
    global _blas_controller
    if _blas_controller is None:
        _blas_controller = ThreadpoolController()
    return _blas_controller.limit(limits=1, user_api="blas")


class StopCriterion(enum.StrEnum):
    """What Algorithm 1's stop test measures between a state's rollouts and its targets.

    ``sum`` is the paper's :math:`e = \\sum |x - x^N|` over samples, dimensions, demonstrations and
    styles: it grows with the number of samples, so one tolerance means different fits for a 2 s and a
    20 s demonstration. ``rms`` is the root mean square, and ``max`` the maximum, of the Euclidean
    deviation :math:`\\lVert x_k - x^N_k \\rVert` over every sample of every target: both are in the
    trajectory's units whatever its sampling.
    """

    sum = "sum"
    rms = "rms"
    max = "max"

    @property
    def symbol(self) -> str:
        """How figures and reports name the criterion's value (``e = Σ|x − x^N|`` for ``sum``)."""
        return {"sum": "e = Σ|x − x^N|", "rms": "RMS |x − x^N|", "max": "max |x − x^N|"}[self.value]


def stop_error(deviations: list[np.ndarray], criterion: StopCriterion) -> float:
    """The stop criterion of one transition state from its deviations :math:`x^N - x`.

    Parameters
    ----------
    deviations : list of ndarray, each (T_k, d)
        The state's rollout minus the target, per demonstration (of every style).
    criterion : StopCriterion
        What is measured (see :class:`StopCriterion`).

    Returns
    -------
    float
        :math:`\\sum |x - x^N|`, or the RMS or maximum of :math:`\\lVert x_k - x^N_k \\rVert`.
    """
    if criterion is StopCriterion.sum:
        total = 0.0
        for deviation in deviations:  # demonstration by demonstration, as Algorithm 1 adds them
            total += float(np.abs(deviation).sum())
        return total
    distances = np.concatenate([np.linalg.norm(deviation, axis=1) for deviation in deviations])
    return float(np.sqrt(np.mean(distances**2)) if criterion is StopCriterion.rms else distances.max())


class IDMP:
    """Incremental DMP: grow a fitted DMP towards new trajectories (Algorithm 1).

    Parameters
    ----------
    dmp : DMP
        The fitted original skill (:math:`\\theta` is never modified): a plain DMP, since the
        growth builds on its normalised kernels :math:`\\Psi` of eq. (2) (not a DMPPlus, nor a
        transition state: keep growing the IDMP that one came from).
    max_increments : int
        Nodes added per call of :meth:`fit` / :meth:`fit_styles` at most.
    tol : float, optional
        Stop criterion :math:`\\delta` of Algorithm 1: growth stops once the error of ``criterion``
        is below it (by default :math:`e = \\sum |x - x^N| < \\delta`, summed over samples,
        dimensions, demonstrations and styles). ``None`` grows ``max_increments`` nodes.
    criterion : {"sum", "rms", "max"}
        What ``tol`` bounds and :attr:`errors_` holds (:class:`StopCriterion`): Algorithm 1's sum, or
        the RMS or maximum deviation, in the trajectory's units whatever its sampling.
    zeta : {"logistic", "softplus"}
        Transformation :math:`\\zeta` of eq. (11); both keep :math:`\\eta > 0`.
    feature_scale : float
        Random node parameters :math:`W_{ej}, \\beta_{ej}` are uniform in
        ``[-feature_scale, feature_scale]``.
    seed : int
        Node ``j`` is drawn from ``numpy.random.default_rng([seed, j])``, so a reloaded skill that
        keeps growing draws the same nodes as one that never stopped.
    rcond : float, optional
        Rank tolerance of Lemma 1 (see :func:`idmp.greville.pinv_append`).
    progress : bool
        Show a progress bar over the increments.

    Attributes
    ----------
    W_e_ : ndarray, shape (n, M)
    beta_e_ : ndarray, shape (M,)
        Parameters of the M enhancement nodes.
    n_increments_ : int
        M, the number of nodes of the last transition state.
    errors_ : ndarray, shape (M + 1,)
        Stop criterion (``criterion``'s) of every transition state (m = 0 is the original DMP)
        against the target it was grown towards.
    styles_ : list of str
        Names of the styles (``[""]`` for single-style growth).
    """

    def __init__(
        self,
        dmp: DMP,
        max_increments: int = 30,
        tol: float | None = None,
        *,
        criterion: StopCriterion | str = StopCriterion.sum,
        zeta: Zeta | str = Zeta.logistic,
        feature_scale: float = 1.0,
        seed: int = 0,
        rcond: float | None = None,
        progress: bool = False,
    ) -> None:
        if isinstance(dmp, DMPPlus):
            raise ValueError(
                "IDMP grows a plain DMP, not a DMPPlus: the growth, eqs. (21)-(24), builds on the normalised "
                "kernels Psi of eq. (2) and the weights theta of a DMP, which DMP+ replaces by truncated "
                "kernels with a slope and a bias each; grow DMP(...).fit(t, x) with the same kernels instead"
            )
        if isinstance(dmp, TransitionState):
            raise ValueError(
                "IDMP grows a fitted DMP, not a transition state: keep growing the IDMP the state came "
                "from (IDMP.fit continues from its last increment)"
            )
        if not isinstance(dmp, DMP) or not hasattr(dmp, "weights_"):
            raise ValueError("IDMP grows a fitted DMP: pass DMP(...).fit(t, x)")
        self.dmp = dmp
        self.max_increments = check_count(max_increments, "max_increments", minimum=0)
        self.tol = None if tol is None else check_positive(tol, "tol")
        self.criterion = StopCriterion(check_choice(criterion, "criterion", StopCriterion))
        self.zeta = check_choice(zeta, "zeta", Zeta, why=" (a positive transformation keeps eta > 0)")
        self.feature_scale = check_positive(feature_scale, "feature_scale")
        self.seed = int(seed)
        self.rcond = rcond
        self.progress = bool(progress)
        n = dmp.n_kernels
        self.W_e_ = np.zeros((n, 0))
        self.beta_e_ = np.zeros(0)
        self.n_increments_ = 0
        self.styles_: list[str] = [""]
        d = dmp.n_dims_
        # Per transition state m = 1..M: modification weights (padded to M nodes) and the target's
        # start, goal, duration and start velocity, one set per style.
        self._theta_C: list[np.ndarray] = []  # each (S, n, d)
        self._theta_U: list[np.ndarray] = []  # each (S, m, d)
        self._targets: list[np.ndarray] = []  # each (S, 3 d + 1): x0, g, xd0, tau
        self.errors_ = np.zeros(0)
        self._d = d

    # -- nodes ------------------------------------------------------------------------------
    def _node(self, j: int) -> tuple[np.ndarray, float]:
        rng = np.random.default_rng([self.seed, j])
        a = self.feature_scale
        return rng.uniform(-a, a, self.dmp.n_kernels), float(rng.uniform(-a, a))

    # -- growth -----------------------------------------------------------------------------
    def fit(self, t, x, xd=None, xdd=None) -> IDMP:
        """Grow towards one new trajectory (or several demonstrations of it), Algorithm 1.

        Continues from the current increments: a skill that was grown (or loaded) before keeps
        its nodes and transition states, and new nodes are added after them.
        """
        return self._grow({"": check_demos(t, x, xd, xdd)})

    def fit_styles(self, t, styles: dict, xd: dict | None = None, xdd: dict | None = None) -> IDMP:
        """Grow towards several styles at once with common features, eqs. (25)-(29).

        ``styles`` maps a name to a trajectory (or a list of demonstrations); ``t`` is one time
        array for all, or a dict like ``styles``.
        """
        if not styles:
            raise ValueError("fit_styles needs at least one style")
        demos = {}
        for name, x in styles.items():
            tk = t[name] if isinstance(t, dict) else t
            demos[str(name)] = check_demos(
                tk, x, None if xd is None else xd[name], None if xdd is None else xdd[name]
            )
        return self._grow(demos)

    def add_style(self, name: str, t, x, xd=None, xdd=None) -> IDMP:
        """Add a style to a grown multi-style skill.

        Its weights at every stored state come from the same nodes; the stored styles are left as they
        were (:func:`idmp.added_style.add_style`).
        """
        return add_style(self, name, t, x, xd, xdd)

    def _grow(self, targets: dict[str, list[Demo]]) -> IDMP:
        # Growth works on small matrices (T x m, m <= a few dozen), where BLAS threads cost more
        # in synchronisation than they gain: run it single-threaded.
        with _single_threaded_blas():
            return self._grow_single_threaded(targets)

    def _grow_single_threaded(self, targets: dict[str, list[Demo]]) -> IDMP:
        dmp = self.dmp
        names = list(targets)
        for demos in targets.values():
            if demos[0].x.shape[1] != self._d:
                raise ValueError(f"target has {demos[0].x.shape[1]} dimensions, the skill has {self._d}")
        # Common phase grid (eq. 29 needs one Psi for all styles): that of the first demonstration;
        # other demonstrations' targets are interpolated onto it in phase. Averaging the targets of
        # demonstrations on one grid gives the same least-squares solution as stacking them.
        s = phase(targets[names[0]][0].t, targets[names[0]][0].t[-1], dmp.o)
        phi = dmp.kernels(s)
        phi_sum = phi.sum(axis=1)
        Psi = normalized_features(phi, s)
        f_original = Psi @ dmp.weights_  # dmp.forcing(s), the first term of eq. (22) in every state
        delta_f = np.concatenate([self._mean_target(demos, s) - f_original for demos in targets.values()], 1)
        lemma1 = LstsqAppend(Psi, np.linalg.pinv(Psi), rcond=self.rcond)
        goals = np.stack([self._target_summary(demos) for demos in targets.values()])
        # The stop criterion rolls every demonstration out once per increment, with the same times,
        # start, goal and duration: the forcing-free part of those rollouts is prepared here, once.
        # Gains, decay and scaling of every transition state are the base DMP's.
        checks = [
            (
                name,
                demo.x,
                PreparedRollout(
                    dmp, demo.t, x0=demo.x[0], g=demo.x[-1], tau=demo.t[-1], xd0=start_velocity(demo)
                ),
                demo.t.size == s.size
                and np.allclose(phase(demo.t, demo.t[-1], dmp.o), s, rtol=1e-12, atol=0),
            )
            for name, demos in targets.items()
            for demo in demos
        ]

        if self.styles_ != names:
            if self.n_increments_:  # the stored transition states are per style: their names must stay
                raise ValueError(
                    f"this skill was grown with styles {self.styles_}; "
                    f"continue with the same styles, got {names}"
                )
            self.styles_ = names
        # Nodes and their activations on the grid, in buffers for every node this call may add: an
        # increment writes one column instead of copying the whole block.
        M0, n = self.n_increments_, dmp.n_kernels
        M_max = M0 + self.max_increments
        W_e, beta_e = np.empty((n, M_max)), np.empty(M_max)
        W_e[:, :M0], beta_e[:M0] = self.W_e_, self.beta_e_
        eta_all = np.empty((s.size, M_max))
        eta_all[:, :M0] = enhancement_nodes(phi, self.W_e_, self.beta_e_, self.zeta)
        f_grown = None
        if M0:
            gamma, upsilon = incremental_features(phi_sum, s, eta_all[:, :M0])
            f_grown = self._grown_on_grid(f_original, Psi, gamma, upsilon, names)
        error = self._errors(checks, [self._forcings(checks, f_grown)])[0]
        errors = [error] if self.errors_.size == 0 else []
        pending: list[list[np.ndarray]] = []  # forcing terms of states whose error is not taken yet
        S, d = len(names), self._d
        increments = range(M0, M_max)
        if self.progress:
            increments = tqdm(increments, desc="IDMP increments", unit="node", leave=False)
        drawn = M0  # nodes W_e[:, :drawn] are drawn
        for m in increments:  # m nodes so far; node m is added
            if self.tol is not None and error < self.tol:
                break
            if m == drawn:  # the next few nodes, drawn together (a tight loop of them is faster)
                drawn = min(M_max, m + _NODES_PER_DRAW)
                for j in range(m, drawn):
                    W_e[:, j], beta_e[j] = self._node(j)
            self.W_e_, self.beta_e_ = W_e[:, : m + 1], beta_e[: m + 1]
            # Only the new node's activations are new; the normalisation of all of them changes.
            eta_all[:, m : m + 1] = enhancement_nodes(phi, W_e[:, m : m + 1], beta_e[m : m + 1], self.zeta)
            gamma, upsilon = incremental_features(phi_sum, s, eta_all[:, : m + 1])
            theta_C, theta_U = solve_appended(lemma1, gamma, upsilon, delta_f)
            self._theta_C.append(theta_C.reshape(n, S, d).transpose(1, 0, 2))
            self._theta_U.append(theta_U.reshape(-1, S, d).transpose(1, 0, 2))
            self._targets.append(goals)
            self.n_increments_ += 1
            forcings = self._forcings(checks, self._grown_on_grid(f_original, Psi, gamma, upsilon, names))
            if self.tol is None:  # no stop decision waits for the error: rolled out with the others below
                pending.append(forcings)
            else:
                error = self._errors(checks, [forcings])[0]
                errors.append(error)
        errors += self._errors(checks, pending)
        # The nodes as contiguous arrays of exactly M columns, as a skill grown node by node has them.
        self.W_e_, self.beta_e_ = W_e[:, : self.n_increments_].copy(), beta_e[: self.n_increments_].copy()
        self.errors_ = np.append(self.errors_, errors)
        return self

    def _mean_target(self, demos: list[Demo], s: np.ndarray) -> np.ndarray:
        targets = []
        for demo in demos:
            sk, fk = self.dmp.targets([demo])
            same_grid = sk.size == s.size and np.allclose(sk, s, rtol=1e-12, atol=0)
            # Phase decreases with time; np.interp wants increasing abscissae.
            targets.append(
                fk
                if same_grid
                else np.column_stack([np.interp(s, sk[::-1], fk[::-1, i]) for i in range(fk.shape[1])])
            )
        return np.mean(targets, axis=0)

    @staticmethod
    def _target_summary(demos: list[Demo]) -> np.ndarray:
        x0 = np.mean([d.x[0] for d in demos], axis=0)
        g = np.mean([d.x[-1] for d in demos], axis=0)
        xd0 = np.mean([start_velocity(d) for d in demos], axis=0)
        tau = np.mean([d.t[-1] for d in demos])
        return np.concatenate([x0, g, xd0, [tau]])

    def _grown_on_grid(self, f, Psi, gamma, upsilon, names) -> dict[str, np.ndarray]:
        """Forcing term of the current state of every style on the common phase grid, eq. (22).

        ``f`` is the original skill's forcing term there, :math:`\\theta^T \\Psi`.
        """
        m = self.n_increments_
        return {
            name: grown_forcing(f, Psi, gamma, upsilon, self._theta_C[m - 1][k], self._theta_U[m - 1][k])
            for k, name in enumerate(names)
        }

    def _forcings(self, checks: list[tuple], f_grown: dict[str, np.ndarray] | None) -> list[np.ndarray]:
        """Forcing term of the current state for each of ``checks``' rollouts, at its phases.

        ``checks`` holds, per demonstration, ``(style, x, rollout, on_grid)``, ``rollout`` a
        :class:`~idmp.primitive.PreparedRollout` to the demonstration's start, goal, duration and
        start velocity on its times; those on the common phase grid (and uniform, so that the
        rollout needs the forcing term at its samples only) reuse ``f_grown``, the state's forcing
        term already computed there (``None`` for the original DMP), the others evaluate the state's.
        """
        forcings = []
        states = {}
        for name, _, rollout, on_grid in checks:
            if on_grid and rollout.uniform and f_grown is not None:
                forcings.append(f_grown[name])
            else:
                if name not in states:
                    states[name] = self.at(self.n_increments_, style=name)
                forcings.append(states[name].forcing(rollout.s))
        return forcings

    def _errors(self, checks: list[tuple], forcings: list[list[np.ndarray]]) -> list[float]:
        """Stop criterion (:func:`stop_error` of ``criterion``) of several states.

        ``forcings[j]`` are state ``j``'s forcing terms from :meth:`_forcings`. Each demonstration's
        rollouts of all the states are integrated together
        (:meth:`~idmp.primitive.PreparedRollout.positions_many`, the values of one rollout at a
        time bit for bit).
        """
        rolled = [check[2].positions_many([f[i] for f in forcings]) for i, check in enumerate(checks)]
        return [
            stop_error([positions[j] - x for (_, x, _, _), positions in zip(checks, rolled)], self.criterion)
            for j in range(len(forcings))
        ]

    # -- transition states ------------------------------------------------------------------
    def at(self, m: int, style: str | None = None) -> Primitive:
        """Transition state ``m``: the original DMP itself for ``m = 0``, else a :class:`TransitionState`."""
        m = check_count(m, "m", minimum=0)
        if m > self.n_increments_:
            raise ValueError(
                f"transition state m = {m} does not exist: this skill has {self.n_increments_} increments"
            )
        if m == 0:
            return self.dmp
        k = self._style_index(style)
        summary = self._targets[m - 1][k]
        d = self._d
        return TransitionState(
            self.dmp,
            self.W_e_[:, :m],
            self.beta_e_[:m],
            self.zeta,
            self._theta_C[m - 1][k],
            self._theta_U[m - 1][k],
            x0=summary[:d],
            g=summary[d : 2 * d],
            xd0=summary[2 * d : 3 * d],
            tau=summary[-1],
        )

    def _style_index(self, style: str | None) -> int:
        if style is None:
            if len(self.styles_) > 1:
                raise ValueError(f"this skill has several styles {self.styles_}: name one")
            return 0
        if style not in self.styles_:
            raise ValueError(f"unknown style {style!r}; this skill has {self.styles_}")
        return self.styles_.index(style)

    def style(self, name: str, m: int | None = None) -> Primitive:
        """A style of a multi-style skill, at its last (or a given) transition state."""
        return self.at(self.n_increments_ if m is None else m, style=name)

    def interpolate(self, a: str, b: str, alpha: float, m: int | None = None) -> Primitive:
        """Blend of two styles by their weights, eq. (30).

        ``alpha = 0`` gives style ``a``, ``alpha = 1`` style ``b``:
        :math:`\\theta^N = (1 - \\alpha) \\theta^N_a + \\alpha \\theta^N_b` (the paper's
        :math:`\\alpha` is ``1 - alpha`` here). With common features this blends the forcing
        terms, and start, goal and duration are blended alike.
        """
        alpha = float(alpha)
        if not 0.0 <= alpha <= 1.0:
            raise ParameterError(f"alpha must lie in [0, 1], got {alpha!r}")
        sa, sb = self.style(a, m), self.style(b, m)
        if not isinstance(sa, TransitionState):  # m = 0: every style is the original DMP
            return sa
        mix = lambda p, q: (1.0 - alpha) * p + alpha * q  # noqa: E731
        return TransitionState(
            self.dmp,
            sa.W_e,
            sa.beta_e,
            self.zeta,
            mix(sa.theta_C, sb.theta_C),
            mix(sa.theta_U, sb.theta_U),
            x0=mix(sa.x0_, sb.x0_),
            g=mix(sa.g_, sb.g_),
            xd0=mix(sa.xd0_, sb.xd0_),
            tau=mix(sa.tau_, sb.tau_),
        )

    def rollout(self, t, *args, **kwargs):
        """Rollout of the grown skill, its last transition state (see :meth:`Primitive.rollout`).

        A multi-style skill has one per style: use ``skill.style(name).rollout(t)``.
        """
        return self.at(self.n_increments_).rollout(t, *args, **kwargs)

    # -- persistence ------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write the whole skill (DMP, nodes, every transition state, settings) to exactly ``path``."""
        dmp_params, arrays = self.dmp.get_state(prefix="dmp.")
        M, S, n, d = self.n_increments_, len(self.styles_), self.dmp.n_kernels, self._d
        theta_U = np.zeros((M, S, M, d))
        for m in range(M):
            theta_U[m, :, : m + 1] = self._theta_U[m]
        arrays.update(
            W_e=self.W_e_,
            beta_e=self.beta_e_,
            errors=self.errors_,
            theta_C=np.array(self._theta_C).reshape(M, S, n, d),
            theta_U=theta_U,
            targets=np.array(self._targets).reshape(M, S, 3 * d + 1),
        )
        settings = {
            "max_increments": self.max_increments,
            "tol": self.tol,
            "zeta": self.zeta,
            "feature_scale": self.feature_scale,
            "seed": self.seed,
            "rcond": self.rcond,
        }
        if self.criterion is not StopCriterion.sum:  # files of Algorithm 1's own skills are unchanged
            settings["criterion"] = self.criterion.value
        persistence.save(path, FORMAT, {"dmp": dmp_params, "idmp": settings, "styles": self.styles_}, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike) -> IDMP:
        """Read a skill written by :meth:`save`; it can keep growing with :meth:`fit`.

        A file of another kind is refused (:func:`idmp.load` reads any kind).
        """
        return persistence.load(path, cls)


def _read(meta: dict, arrays) -> IDMP:
    skill = IDMP(DMP.from_state(meta["dmp"], arrays, prefix="dmp."), **meta["idmp"])
    skill.styles_ = list(meta["styles"])
    skill.W_e_, skill.beta_e_, skill.errors_ = arrays["W_e"], arrays["beta_e"], arrays["errors"]
    M = skill.W_e_.shape[1]
    skill.n_increments_ = M
    skill._theta_C = [arrays["theta_C"][m] for m in range(M)]
    skill._theta_U = [arrays["theta_U"][m][:, : m + 1] for m in range(M)]
    skill._targets = [arrays["targets"][m] for m in range(M)]
    return skill


FORMAT = persistence.register_format(persistence.Format("idmp.IDMP", 1), _read)
