r"""An envelope and a barrier gain fitted to the plan, so that the envelope means a distance at the pen.

The envelope of (35), :math:`-k_1 v(t) < e_i < k_2 v(t)`, bounds *joint* errors in radians.  The
paper's numbers (:math:`v_0 = 0.02, v_\infty = 0.005` rad) were chosen for its letters; what a user
asks of an execution is a distance at the pen: "within 2 mm of the plan".  Along a plan the pen moves
by :math:`\|J_i(q_d(t))\|` per radian of joint :math:`i` (the column norm of the translational
Jacobian), so if every joint keeps its share

.. math:: |e_i| \le b_i = \frac{\beta}{n \max_t \|J_i(q_d(t))\|}

the pen's error is at most :math:`\sum_i \|J_i\| |e_i| \le \beta` at every sample: inside the envelope
means within :math:`\beta` of the plan.  :func:`fit_envelope` sets the final width to those
:math:`b_i` (:math:`v_\infty = \min_i b_i`, :math:`k_1 = k_2 = b / v_\infty`), the initial width to the
given envelope's ratio :math:`v_0 / v_\infty` of it (room for an untrained network's first errors), or
to twice the initial joint error if that is larger, and keeps the decay :math:`\kappa`.

The barrier gain follows the torque the plan needs.  The nominal model is off by a fraction
:math:`\epsilon` (``model_error``) of its torque :math:`\hat\tau(t)`; before the network has learnt it,
the barrier feedback (43) alone must hold that much at the clip :math:`\xi_{max}` of the envelope:

.. math::

    F_i(\xi_{max} b_i) = \frac{k_b \xi_{max}}{b_i (1 - \xi_{max}^2)}
    \ge \epsilon \max_t |\hat\tau_i(t)|
    \;\Rightarrow\;
    k_b = \max\Big(k_b^0, \max_i \epsilon \max_t|\hat\tau_i| \, b_i \frac{1 - \xi_{max}^2}{\xi_{max}}\Big),

never below the given gain :math:`k_b^0`.

The adaptation gain follows the plan's speed through the network's input :math:`z = (q_d, \dot q_d)`.
The plan crosses :math:`r(t) = \|\dot z(t) / w\|` RBF widths :math:`w` a second; a region is learnt
in about :math:`1/\gamma` (``gamma`` is normalised by the feature energy, ``docs/controller.md``), so
that it is learnt while the plan is still in it,

.. math:: \gamma = \max\big(\gamma^0, 3 \operatorname{median}_t r(t)\big).

On WPI's Touch recording :math:`r` is about 8 widths a second (the given 20 stays); on 20-60 s of
quicker strokes about 22, and :math:`\gamma = 66` takes ``incremental_nn``'s tracking RMSE from
0.10-0.16 to under 0.09 mm (``docs/own-skills.md``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from idmp.control.envelope import Envelope
from idmp.control.gains import NNGains
from idmp.errors import ParameterError

__all__ = ["GAMMA_PER_WIDTH_RATE", "fit_envelope", "joint_shares", "width_rate"]

#: :math:`\gamma` per RBF width crossed a second (the 3 of the rule above).
GAMMA_PER_WIDTH_RATE = 3.0


def width_rate(qd: np.ndarray, qdd: np.ndarray, widths: np.ndarray) -> np.ndarray:
    r"""RBF widths the plan crosses a second, per sample: (T, n), (T, n), (2n,) -> (T,).

    :math:`\|\dot z / w\|` with :math:`\dot z = (\dot q_d, \ddot q_d)`.
    """
    zdot = np.hstack([np.asarray(qd, dtype=float), np.asarray(qdd, dtype=float)])
    return np.linalg.norm(zdot / np.asarray(widths, dtype=float), axis=1)


def joint_shares(J: np.ndarray, bound: float) -> np.ndarray:
    """Each joint's share :math:`b_i = \\beta / (n \\max_t \\|J_i\\|)` of the pen's bound ``bound``.

    Parameters
    ----------
    J : (T, 3, n)
        Translational Jacobian of the pen along the plan.
    bound : float
        :math:`\\beta`, metres (> 0).
    """
    if not (np.isfinite(bound) and bound > 0):
        raise ParameterError(f"bound must be a finite number > 0 m, got {bound!r}")
    J = np.asarray(J, dtype=float)
    reach = np.linalg.norm(J, axis=1).max(axis=0)  # (n,): the pen's metres per radian, worst posture
    if np.any(reach <= 0):
        raise ParameterError(
            f"joint(s) {np.flatnonzero(reach <= 0).tolist()} never move the pen along the plan"
        )
    return bound / (J.shape[2] * reach)


def fit_envelope(
    J: np.ndarray,
    tau: np.ndarray,
    bound: float,
    *,
    model_error: float,
    envelope: Envelope,
    gains: NNGains,
    initial_error: np.ndarray | None = None,
    qd: np.ndarray | None = None,
    qdd: np.ndarray | None = None,
) -> tuple[Envelope, NNGains]:
    """The envelope that keeps the pen within ``bound`` of the plan, and the gains the plan needs.

    The barrier gain follows its torque; with ``qd, qdd`` the adaptation gain its speed.

    Parameters
    ----------
    J : (T, 3, n)
        Translational Jacobian of the pen along the plan.
    tau : (T, n)
        The nominal model's torque along the plan, N m.
    bound : float
        :math:`\\beta`: the pen's distance from the plan the envelope allows, metres.
    model_error : float
        :math:`\\epsilon`: the nominal model's relative error.
    envelope, gains : Envelope, NNGains
        What is not fitted is taken from these (the decay; every gain but ``k_b``), and so are the
        ratio :math:`v_0 / v_\\infty` and the floor of ``k_b``.
    initial_error : (n,), optional
        :math:`e(0)`, rad: the initial width is at least twice it.
    qd, qdd : (T, n), optional
        The plan's joint velocities and accelerations: with them ``gamma`` is fitted too.

    Returns
    -------
    Envelope, NNGains
    """
    b = joint_shares(J, bound)
    vinf = float(b.min())
    k = b / vinf
    v0 = vinf * envelope.v0 / envelope.vinf
    if initial_error is not None:
        v0 = max(v0, float(np.max(2.0 * np.abs(initial_error) / k)))
    xi = gains.xi_max
    needed = model_error * np.abs(np.asarray(tau, dtype=float)).max(axis=0) * b * (1.0 - xi**2) / xi
    k_b = max(float(gains.k_b), float(needed.max()))
    gamma = float(gains.gamma)
    if qd is not None and qdd is not None:
        gamma = max(gamma, GAMMA_PER_WIDTH_RATE * float(np.median(width_rate(qd, qdd, gains.widths))))
    fitted = Envelope(v0=v0, vinf=vinf, kappa=envelope.kappa, k1=k, k2=k.copy())
    return fitted, dataclasses.replace(gains, k_b=k_b, gamma=gamma)
