"""Gains of the adaptive NN law (32) and its weight update (44).

One dataclass shared by the NN controllers (:mod:`idmp.control.controllers`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from numpy.typing import ArrayLike

from idmp.control.rbf import IncrementalRBF
from idmp.validation import keyword_default


@dataclass
class NNGains:
    """Gains of law (32)/(44) (see ``docs/controller.md``).

    Attributes
    ----------
    Lambda : float or (n,)
        ``Lambda`` in ``alpha = q_d' + Lambda e`` (1/s); must exceed ``envelope.kappa``. Default 30.
    K_tau : float or (n,)
        Velocity-error gain ``K_tau`` (N m s/rad). Default 0.1.
    k_b : float
        Barrier gain of ``F(e)`` (N m rad). Default 5e-5 (``F`` ~ ``K_tau Lambda e`` at half the
        final envelope; at ``xi_max`` its stiffness stays below what a 1 kHz loop tolerates).
    xi_max : float
        Normalised error at which ``F`` is clipped in the discrete loop. Default 0.95.
    gamma : float
        Adaptation gain: ``Gamma_s = gamma I``, divided by the mean feature energy when
        ``normalise_gamma``. Default 20.
    k_s : float
        Leakage ``K_s`` (sigma-modification). Default 1e-3.
    robust_u : float or (n,)
        Robust-term amplitude ``u`` of ``tau_r = u tanh(u delta / varpi)`` (N m). Default 0.02.
    robust_varpi : float
        ``varpi`` (N m rad/s, so that ``u delta / varpi`` is dimensionless; smaller is closer to
        ``u sign(delta)``). Default 0.01.
    widths : (2n,)
        RBF widths for ``z = (q_d, q_d')``: rad then rad/s. Default 0.05 rad, 0.25 rad/s.
    add_radius : float
        New centre where the plan is farther than this many widths from all centres. Default: that
        of :class:`~idmp.control.rbf.IncrementalRBF` (1.0).
    normalise_gamma : bool
        Use ``Gamma_s = gamma / mean_t |S(z_d(t))|^2``: the adaptation loop's gain is
        ``Gamma_s |S|^2 / M``, so normalising by the feature energy along the plan lets one ``gamma``
        serve any centre layout (a chain of centres one width apart has ``|S|^2 ~ 1.8``, a 6-D
        lattice ~30).  Default True.
    s_min : float
        Features below this are treated as exactly zero (both in ``W^T S`` and in (44)), so a step
        touches only the active centres. Default 1e-6 (0 keeps every centre).
    """

    Lambda: ArrayLike = 30.0
    K_tau: ArrayLike = 0.1
    k_b: float = 5e-5
    xi_max: float = 0.95
    gamma: float = 20.0
    k_s: float = 1e-3
    robust_u: ArrayLike = 0.02
    robust_varpi: float = 0.01
    widths: ArrayLike = field(default_factory=lambda: [0.05] * 3 + [0.25] * 3)
    add_radius: float = keyword_default(IncrementalRBF, "add_radius")
    normalise_gamma: bool = True
    s_min: float = 1e-6
