"""A style added to a grown multi-style skill: its weights at every stored transition state.

With common features (25)-(29) every style shares the skill's enhancement nodes, which are drawn from
``rng([seed, j])`` whatever the data, and each style's modification weights are a least-squares solve
of its own target columns against the same features.  A new style's weights at state m therefore do
not depend on the other styles: solving them state by state from the stored nodes gives what growing
all the styles together would have given (with ``tol=None``; a stop criterion would have seen every
style's error), and leaves the stored styles' states exactly as they were.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .basis import normalized_features
from .errors import ParameterError
from .greville import LstsqAppend, solve_appended
from .phase import phase
from .transition import enhancement_nodes, incremental_features
from .validation import check_demos

__all__ = ["add_style"]


def add_style(skill: Any, name: str, t, x, xd=None, xdd=None) -> Any:
    """Add style ``name`` to a grown multi-style ``skill`` (an :class:`idmp.IDMP`), in place; returns it.

    For every stored state :math:`m = 1 .. M` the new style's weights solve eq. (23) on the features
    of the skill's first m nodes,

    .. math::

        [\\theta^C_m; \\theta^U_m] = \\arg\\min \\left\\| \\frac{\\Gamma_m}{1 - \\Gamma_m}
        (f_{tar} - \\theta^T \\Psi) - [\\Psi, -\\Upsilon_m] W \\right\\|,

    on the new demonstration's own phase grid (the same grid as the skill's first style's when the
    demonstrations have the same number of uniform samples, as aligned demonstrations do).

    Raises
    ------
    ParameterError
        The skill has not grown, or already has a style of that name.
    """
    name = str(name)
    if skill.n_increments_ == 0:
        raise ParameterError(
            "add_style needs a grown skill (n_increments_ > 0); grow it with fit_styles first"
        )
    if name in skill.styles_:
        raise ParameterError(f"the skill already has a style {name!r} (styles {skill.styles_})")
    demos = check_demos(t, x, xd, xdd)
    if demos[0].x.shape[1] != skill._d:
        raise ParameterError(f"style {name!r} has {demos[0].x.shape[1]} dimensions, the skill has {skill._d}")
    dmp = skill.dmp
    s = phase(demos[0].t, demos[0].t[-1], dmp.o)
    delta_f = skill._mean_target(demos, s) - dmp.forcing(s)
    phi = dmp.kernels(s)
    phi_sum = phi.sum(axis=1)
    Psi = normalized_features(phi, s)
    lemma1 = LstsqAppend(Psi, np.linalg.pinv(Psi), rcond=skill.rcond)
    goals = skill._target_summary(demos)
    n, d = dmp.n_kernels, skill._d
    eta = np.zeros((s.size, 0))
    for m in range(1, skill.n_increments_ + 1):  # the nodes one by one, as the growth added them
        node = enhancement_nodes(phi, skill.W_e_[:, m - 1 : m], skill.beta_e_[m - 1 : m], skill.zeta)
        eta = np.column_stack([eta, node])
        gamma, upsilon = incremental_features(phi_sum, s, eta)
        theta_C, theta_U = solve_appended(lemma1, gamma, upsilon, delta_f)
        skill._theta_C[m - 1] = np.concatenate(
            [skill._theta_C[m - 1], theta_C.reshape(n, 1, d).transpose(1, 0, 2)]
        )
        skill._theta_U[m - 1] = np.concatenate(
            [skill._theta_U[m - 1], theta_U.reshape(-1, 1, d).transpose(1, 0, 2)]
        )
        skill._targets[m - 1] = np.concatenate([skill._targets[m - 1], goals[None]])
    skill.styles_.append(name)
    return skill
