"""DMP+ (Wang, Wu, Chan and Tee, IROS 2016): truncated kernels and local biases.

The paper's comparison method. Each kernel carries a local linear model in the phase, and
kernels are truncated to exactly zero outside :math:`h_i (s - c_i)^2 \\le k_t^2`:

.. math::

    f(s) = \\frac{\\sum_i \\tilde\\psi_i(s) (w_i s + b_i)}{\\sum_i \\tilde\\psi_i(s)}, \\qquad
    \\tilde\\psi_i(s) = \\begin{cases} \\varphi_i(s) & h_i (s - c_i)^2 \\le k_t^2 \\\\
    0 & \\text{otherwise} \\end{cases}

(scaled by the same forcing gain as the DMP, eq. 1). With ``solver="local"`` (the DMP+ paper's
choice) each kernel's :math:`(w_i, b_i)` is fitted by weighted least squares with weights
:math:`\\tilde\\psi_i` (locally weighted regression); ``solver="global"`` solves all of them at once
by least squares on the same features. Because kernels are truncated, a change of the trajectory
in one part of the movement only concerns the kernels whose support overlaps it:
:meth:`DMPPlus.modify` refits those and leaves every other kernel's model exactly as it was.

Where no truncated kernel is active, :math:`f = 0`. The bias of the last kernel makes
:math:`f(s) \\to b_n \\ne 0` as :math:`s \\to c_n`; the reproduction over the demonstrated duration
is unaffected, but unlike the DMP's :math:`\\theta^T\\Psi(s)` the forcing term does not vanish
by construction at the goal.
"""

from __future__ import annotations

import enum

import numpy as np

from . import persistence
from .dmp import DMP
from .validation import check_choice, check_demos, check_positive, keyword_default

# "global" is a Python keyword, so the members are given by name -> value (members Solver.local and
# Solver["global"]), which keeps every member's name equal to its value as for the other choices.
Solver = enum.StrEnum("Solver", {"local": "local", "global": "global"}, module=__name__)
Solver.__doc__ = "How DMP+ fits its local models: per kernel (the DMP+ paper's LWR) or by one least squares."


@persistence.register_kind
class DMPPlus(DMP):
    """DMP+ with truncated kernels and local biases.

    Parameters
    ----------
    n_kernels : int
        Number of kernels; each has two parameters (weight and bias) per dimension.
    truncation : float
        :math:`k_t`: kernel ``i`` is zero where :math:`h_i (s - c_i)^2 > k_t^2`.
    solver : {"local", "global"}
        Per-kernel weighted least squares (DMP+) or one global least-squares solve.
    **kwargs
        As for :class:`~idmp.DMP` (K, D, o, placement, overlap, scaling, seed, ...).

    Attributes
    ----------
    weights_ : ndarray, shape (2 n, d)
        Slopes :math:`w_i` (first ``n`` rows) and biases :math:`b_i` (last ``n`` rows).
    """

    _PARAMS = DMP._PARAMS + ("truncation", "solver")

    def __init__(
        self,
        n_kernels: int = keyword_default(DMP, "n_kernels"),
        *,
        truncation: float = 3.0,
        solver: Solver | str = Solver.local,
        **kwargs,
    ) -> None:
        super().__init__(n_kernels, **kwargs)
        self.truncation = check_positive(truncation, "truncation")
        self.solver = check_choice(solver, "solver", Solver)

    def truncated_kernels(self, s: np.ndarray) -> np.ndarray:
        """:math:`\\tilde\\psi_i(s)`, shape (T, n): the kernels, zero outside their support."""
        s = np.asarray(s, dtype=float)
        inside = self.widths_ * (s[:, None] - self.centres_) ** 2 <= self.truncation**2
        return np.where(inside, self.kernels(s), 0.0)

    def features(self, s: np.ndarray) -> np.ndarray:
        """Design matrix ``[psi~ s / sum psi~ | psi~ / sum psi~]``, shape (T, 2 n).

        Zero rows where no kernel is active.
        """
        psi = self.truncated_kernels(s)
        total = psi.sum(axis=1)
        normalised = np.divide(psi, total[:, None], out=np.zeros_like(psi), where=total[:, None] > 0)
        return np.hstack([normalised * np.asarray(s)[:, None], normalised])

    def _solve(self, features: np.ndarray, target: np.ndarray, s: np.ndarray) -> np.ndarray:
        if self.solver == Solver["global"]:
            return np.linalg.lstsq(features, target, rcond=None)[0]
        return self._local_fit(
            s, target, np.arange(self.n_kernels), np.zeros((2 * self.n_kernels, target.shape[1]))
        )

    def _local_fit(
        self, s: np.ndarray, target: np.ndarray, kernels: np.ndarray, weights: np.ndarray
    ) -> np.ndarray:
        """Weighted least squares of ``target ~ w_i s + b_i`` with weights psi~_i, for the given kernels."""
        psi = self.truncated_kernels(s)
        n = self.n_kernels
        regressors = np.column_stack([s, np.ones_like(s)])
        for i in kernels:
            active = psi[:, i] > 0
            if active.sum() < 2:  # a kernel seen by fewer than two samples keeps a flat model
                weights[i], weights[n + i] = 0.0, target[active].mean(axis=0) if active.any() else 0.0
                continue
            root = np.sqrt(psi[active, i])[:, None]
            coef = np.linalg.lstsq(regressors[active] * root, target[active] * root, rcond=None)[0]
            weights[i], weights[n + i] = coef[0], coef[1]
        return weights

    def support(self) -> tuple[np.ndarray, np.ndarray]:
        """Phase interval ``[low, high]`` of every kernel's truncated support."""
        half = self.truncation / np.sqrt(self.widths_)
        return self.centres_ - half, self.centres_ + half

    def modify(self, t, x, changed) -> DMPPlus:
        """Adapt the skill to a modified trajectory, refitting only the kernels it concerns.

        Parameters
        ----------
        t, x : array_like
            The modified trajectory (one demonstration).
        changed : array_like of bool, shape (T,), or (t_start, t_end)
            The samples that were modified, as a mask or a time window (seconds, same clock as
            ``t``). It cannot be inferred from the reproduction, whose own fitting error and
            dynamics spread any change over the rest of the movement.

        Returns
        -------
        self
            With the local models of the kernels whose support overlaps a changed sample
            refitted (every other kernel's model bit for bit unchanged), and the start, goal and
            duration of the new trajectory. ``modified_kernels_`` lists the refitted kernels.
        """
        self._check_fitted()
        demos = check_demos(t, x)
        demo = demos[0]
        if isinstance(changed, tuple) and len(changed) == 2:
            t_abs = np.asarray(t, dtype=float)
            changed = (t_abs >= changed[0]) & (t_abs <= changed[1])
        changed = np.asarray(changed, dtype=bool)
        if changed.shape != (demo.t.size,):
            raise ValueError(
                f"changed must be a boolean mask of shape ({demo.t.size},) or a (t_start, t_end) window, "
                f"got shape {changed.shape}"
            )
        s, target = self.targets(demos)
        low, high = self.support()
        s_changed = s[changed]
        touched = np.flatnonzero([np.any((s_changed >= lo) & (s_changed <= hi)) for lo, hi in zip(low, high)])
        self.modified_kernels_ = touched
        if touched.size:
            if self.solver == Solver.local:
                self.weights_ = self._local_fit(s, target, touched, self.weights_.copy())
            else:
                self.weights_ = self._refit_global(s, target, touched)
        self.x0_, self.g_, self.tau_ = demo.x[0], demo.x[-1], float(demo.t[-1])
        return self

    def _refit_global(self, s: np.ndarray, target: np.ndarray, touched: np.ndarray) -> np.ndarray:
        """Least squares over the touched kernels' columns, the others held fixed."""
        F = self.features(s)
        n = self.n_kernels
        cols = np.concatenate([touched, n + touched])
        fixed = np.setdiff1d(np.arange(2 * n), cols)
        weights = self.weights_.copy()
        residual = target - F[:, fixed] @ weights[fixed]
        weights[cols] = np.linalg.lstsq(F[:, cols], residual, rcond=None)[0]
        return weights
