"""The control laws as allocation-free compiled kernels, for a loop that fuses them with the plant's I/O.

:func:`~idmp.control.controllers.nn_step` states law (32)/(44) in array form; on a 3-joint arm with a
hundred active centres its temporaries (the gathered ``K x n`` weights, the outer product, a dozen
length-``n`` vectors) cost several times the arithmetic.  :func:`nn_law` and :func:`pd_law` compute
the same floating-point operations, in the same order, in scalar loops that write into the caller's
arrays: their torques and weight updates equal ``nn_step``'s and :func:`pd_torque`'s bit for bit
(``tests/idmp/test_control.py``).  The order that matters: numba's ``sum(axis)`` adds the terms one after
the other onto ``0.0``, and ``tau`` is summed term by term from the left, exactly as written in
``nn_step``.

A controller hands its law to such a loop as a :class:`CompiledLaw`
(:meth:`~idmp.control.controllers.Controller.compiled_law`): the law's name and the arrays it reads
(and, for the NN law, updates in place).

Computed torque needs the nominal model's inverse dynamics at the *measured* state, which no kernel of
this package can evaluate (the model is the simulator's).  Its compiled part is the acceleration command
:func:`ct_command` (``q_d'' + Kd e' + Kp e``, as
:func:`~idmp.control.controllers.computed_torque` forms it); a loop that fuses it calls the model's
inverse dynamics on that command itself and subtracts ``tau^_e`` from the result.
"""

from __future__ import annotations

import enum
from typing import NamedTuple

import numpy as np

from idmp.control._jit import maybe_njit


class LawKind(enum.StrEnum):
    """The kernel a :class:`CompiledLaw` runs."""

    pd = "pd"  # :func:`pd_law`
    nn = "nn"  # :func:`nn_law`
    ct = "ct"  # :func:`ct_command`: computed torque's acceleration command (the loop adds the dynamics)


class CompiledLaw(NamedTuple):
    """A controller's law for a fused loop: the kernel's kind and its arrays.

    ``kind`` names the kernel (:class:`LawKind`; for ``LawKind.ct``, the acceleration command of
    computed torque, the loop evaluates the inverse dynamics), ``arrays`` are its arguments after
    ``(k, q, qd, tau_e_hat)`` (``(k, q, qd)`` for ``LawKind.ct``), in order (the NN law updates its
    weight store and leakage scale among them in place).
    """

    kind: LawKind
    arrays: tuple[np.ndarray, ...]


def _pd_law_row(
    q: np.ndarray, qd: np.ndarray, te: np.ndarray, row: np.ndarray, g: np.ndarray, tau: np.ndarray
) -> None:
    """:func:`_pd_law` of one step, ``row = D[k]``."""
    n = q.shape[0]
    for i in range(n):
        tau[i] = g[i] * (row[i] - q[i]) + g[n + i] * (row[n + i] - qd[i]) + row[2 * n + i] - te[i]


pd_law_row = maybe_njit(_pd_law_row, error_model="numpy")
"""Compiled :func:`_pd_law_row` (a fused loop passes it views of its own packed tables)."""


def _pd_law(
    k: int, q: np.ndarray, qd: np.ndarray, te: np.ndarray, D: np.ndarray, g: np.ndarray, tau: np.ndarray
) -> None:
    """PD with gravity feed-forward into ``tau``: ``Kp e + Kd e' + G^(q_d) - tau_e_hat``.

    ``D`` rows are ``[q_d, q_d', G^]`` (T, 3n); ``g = [Kp (n), Kd (n)]``.
    """
    pd_law_row(q, qd, te, D[k], g, tau)


def _nn_law_row(
    q: np.ndarray,
    qd: np.ndarray,
    te: np.ndarray,
    row: np.ndarray,
    idx: np.ndarray,
    s: np.ndarray,
    m_act: int,
    U: np.ndarray,
    c: np.ndarray,
    p: np.ndarray,
    tau: np.ndarray,
) -> None:
    """:func:`_nn_law` of one step: ``row = P[k]``, ``idx = SI[k]``, ``s = SV[k]``, ``m_act = SN[k]``.

    A fused loop passes views of its own packed tables.
    """
    n = q.shape[0]
    nn2 = n * n
    o = 3 * n + 2 * nn2
    k_b, xi_max, varpi, gdt, k_s = p[3 * n], p[3 * n + 1], p[3 * n + 2], p[3 * n + 3], p[3 * n + 4]
    last = m_act + 1 if m_act < idx.shape[0] else m_act  # the actives and one padding entry
    # (U^T S)_i, summed onto 0.0 in centre order like numba's sum(axis=0); parked in tau
    if n == 3:
        w0 = w1 = w2 = 0.0
        for m in range(last):
            r, sm = idx[m], s[m]
            w0 += sm * U[r, 0]
            w1 += sm * U[r, 1]
            w2 += sm * U[r, 2]
        tau[0], tau[1], tau[2] = w0, w1, w2
    else:
        for i in range(n):
            w = 0.0
            for m in range(last):
                w += s[m] * U[idx[m], i]
            tau[i] = w
    cw = c[0]
    for i in range(n):
        e = row[i] - q[i]
        delta = row[n + i] + p[i] * e - qd[i]
        a = 0.0  # (M^ alpha')_i, summed onto 0.0 in j order like numba's sum(axis=1)
        for j in range(n):
            a += row[3 * n + i * n + j] * (row[2 * n + j] + p[j] * (row[n + j] - qd[j]))
        b = 0.0  # (C^ alpha)_i
        for j in range(n):
            b += row[3 * n + nn2 + i * n + j] * (row[n + j] + p[j] * (row[j] - q[j]))
        bound = row[o + 2 * n + i] if e > 0 else -row[o + n + i]
        xi = np.minimum(np.maximum(e / bound, -xi_max), xi_max)
        u = p[2 * n + i]
        tau[i] = (
            a
            + b
            + row[o + i]
            + p[n + i] * delta
            + k_b * xi / (bound * (1.0 - xi * xi))
            - te[i]
            + u * np.tanh(u * delta / varpi)
            + cw * tau[i]
        )
    c[0] = cw * (1.0 - gdt * k_s)
    scale = gdt / c[0]
    if n == 3:
        d0 = row[3] + p[0] * (row[0] - q[0]) - qd[0]
        d1 = row[4] + p[1] * (row[1] - q[1]) - qd[1]
        d2 = row[5] + p[2] * (row[2] - q[2]) - qd[2]
        for m in range(last):
            r, sm = idx[m], s[m]
            U[r, 0] = U[r, 0] + sm * d0 * scale
            U[r, 1] = U[r, 1] + sm * d1 * scale
            U[r, 2] = U[r, 2] + sm * d2 * scale
    else:
        for j in range(n):
            d = row[n + j] + p[j] * (row[j] - q[j]) - qd[j]
            for m in range(last):
                r = idx[m]
                U[r, j] = U[r, j] + s[m] * d * scale


nn_law_row = maybe_njit(_nn_law_row, error_model="numpy")
"""Compiled :func:`_nn_law_row` (same source; plain Python without numba)."""


def _nn_law(
    k: int,
    q: np.ndarray,
    qd: np.ndarray,
    te: np.ndarray,
    P: np.ndarray,
    SI: np.ndarray,
    SN: np.ndarray,
    SV: np.ndarray,
    U: np.ndarray,
    c: np.ndarray,
    p: np.ndarray,
    tau: np.ndarray,
) -> None:
    """:func:`~idmp.control.controllers.nn_step` into ``tau``, without temporaries.

    The same arguments, plus ``SN[k]``, the number of active centres of step ``k``: the leading
    entries of ``SI[k]``.

    The padding entries of a row all point at the scratch row ``N`` of ``U`` with feature ``0``; in
    ``nn_step`` they add ``0 * U[N]`` to ``W^T S`` and write ``U[N] + 0 * delta * Gamma_s dt / c``
    back, each time the same value.  One such term and one such write stand for all of them here
    (adding ``+-0`` twice is adding it once; a non-finite ``delta`` poisons the scratch row as it does
    there).  Three joints take a path with one pass over the active centres (three independent sums
    in the same order each).
    """
    nn_law_row(q, qd, te, P[k], SI[k], SV[k], SN[k], U, c, p, tau)


def _ct_command_row(q: np.ndarray, qd: np.ndarray, row: np.ndarray, g: np.ndarray, a: np.ndarray) -> None:
    """:func:`_ct_command` of one step, ``row = D[k]``."""
    n = q.shape[0]
    for i in range(n):
        # computed_torque's qdd_d + kd * ed + kp * e, summed from the left as numpy evaluates it
        a[i] = row[2 * n + i] + g[n + i] * (row[n + i] - qd[i]) + g[i] * (row[i] - q[i])


ct_command_row = maybe_njit(_ct_command_row, error_model="numpy")
"""Compiled :func:`_ct_command_row` (a fused loop passes it views of its own packed tables)."""


def _ct_command(k: int, q: np.ndarray, qd: np.ndarray, D: np.ndarray, g: np.ndarray, a: np.ndarray) -> None:
    """Computed torque's acceleration command into ``a``: ``q_d'' + Kd e' + Kp e``.

    The acceleration :func:`~idmp.control.controllers.computed_torque` hands the nominal model's
    inverse dynamics.

    ``D`` rows are ``[q_d, q_d', q_d'']`` (T, 3n); ``g = [Kp (n), Kd (n)]``.
    """
    ct_command_row(q, qd, D[k], g, a)


pd_law = maybe_njit(_pd_law, error_model="numpy")
"""Compiled :func:`_pd_law` (same source; plain Python without numba)."""

nn_law = maybe_njit(_nn_law, error_model="numpy")
"""Compiled :func:`_nn_law` (same source; plain Python without numba)."""

ct_command = maybe_njit(_ct_command, error_model="numpy")
"""Compiled :func:`_ct_command` (same source; plain Python without numba)."""
