"""One compiled call per control step: force estimate, control law, saturation, log and checks fused.

The 1 kHz loop of :func:`pipeline.sim.execute` reads the state and (in the contact band) the contact
points from pybullet, makes one call into a kernel of this module, commands the torque it returns and
steps the physics.  The kernel does, in this order and with the floating-point operations the
per-step Python did before (so every logged value is unchanged, bit for bit):

1. the contact force ``F`` from the contact point's normal and friction forces and directions, as
   :func:`pipeline.sim.scenes.contact_force` sums them, and its torque estimate
   ``tau^_e = gain J(q)^T F`` (zero when the force is zero),
2. the controller's law (:mod:`idmp.control.kernels`, from
   :meth:`~idmp.control.controllers.Controller.compiled_law`),
3. the actuator saturation to ``+-tau_max`` (``min(max(tau, lo), hi)`` as Python's builtins pick),
4. one row of the run table: ``q, q', tau^_e, tau, F`` (:data:`COLUMNS`),
5. every ``check_every`` steps the divergence and (optional) envelope checks; the returned status
   says whether the run must stop after this step (:data:`DIVERGED`, :data:`VIOLATED`).

numba unboxes every array argument on every call (~50 ns each), so a step takes four arrays whatever
the law (:func:`pack_run`): one float table with a row per step (the run table of :func:`run_table`,
then the law's per-step columns), one integer table (the NN law's active centres), one vector of
constants (:func:`run_constants`, then the law's gains and mutable scalars) and the NN law's weight
store.
"""

from __future__ import annotations

import math

import numpy as np

from idmp.control._jit import maybe_njit, specialised
from idmp.control.kernels import CompiledLaw, nn_law_row, pd_law_row
from pipeline.sim.kinematics import ArmGeometry, jacobian_transpose_into

#: Column slices of the run table, (T, 24): the checks' inputs (written before the loop), then the log.
COLUMNS = {
    "q_d": slice(0, 3),
    "lower": slice(3, 6),
    "upper": slice(6, 9),
    "q": slice(9, 12),
    "qd": slice(12, 15),
    "tau_e_hat": slice(15, 18),
    "tau": slice(18, 21),
    "force": slice(21, 24),
}
#: Columns of the run table proper; a law's per-step columns follow them in the packed table.
RUN_WIDTH = 24
#: Length of :func:`run_constants`; a law's constants follow them in the packed vector.
N_CONSTANTS = 8
#: Statuses a step returns: go on, diverged (non-finite state or torque, or error beyond ``max_error``),
#: envelope violated with ``stop_on_violation``.
OK, DIVERGED, VIOLATED = 0, 1, 2


def run_constants(
    gain: float,
    geom: ArmGeometry,
    tau_max: float,
    max_error: float,
    check_every: int,
    stop_on_violation: bool,
) -> np.ndarray:
    """``[gain, l1, l2, lp, tau_max, max_error, check_every, stop_on_violation]`` as one float vector."""
    return np.array(
        [gain, geom.l1, geom.l2, geom.lp, tau_max, max_error, check_every, float(stop_on_violation)],
        dtype=float,
    )


def run_table(q_d: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The run table (:data:`COLUMNS`) with the checks' inputs filled in and the log zeroed."""
    R = np.zeros((len(q_d), 24))
    R[:, COLUMNS["q_d"]], R[:, COLUMNS["lower"]], R[:, COLUMNS["upper"]] = q_d, lower, upper
    return R


def pack_run(
    law: CompiledLaw, R: np.ndarray, X: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The four arrays a fused step takes for ``law``: ``(F, I, V, U)``.

    ``F`` is the run table ``R`` (its :data:`COLUMNS` first) with the law's per-step float columns
    appended, ``I`` the law's per-step integers, ``V`` the run constants ``X`` then the law's
    constants and mutable scalars, ``U`` the NN law's weight store itself (updated in place).
    :func:`unpack_run` writes the scalars the law updated back into its arrays.
    """
    if law.kind == "nn":
        P, SI, SN, SV, U, c, p = law.arrays
        F = np.hstack([R, P, SV])
        I = np.ascontiguousarray(np.hstack([SN.reshape(-1, 1), SI]), dtype=np.int64)  # noqa: E741
        V = np.concatenate([X, p, c])
    elif law.kind == "pd":
        D, g = law.arrays
        F = np.hstack([R, D])
        I, U = np.zeros((1, 1), dtype=np.int64), np.zeros((1, 3))  # noqa: E741  (unused by the PD step)
        V = np.concatenate([X, g])
    else:
        raise ValueError(f"no fused step for a law of kind {law.kind!r}")
    return np.ascontiguousarray(F, dtype=float), I, np.ascontiguousarray(V, dtype=float), U


def unpack_run(law: CompiledLaw, V: np.ndarray) -> None:
    """After the loop: the law's mutable scalars (the NN law's leakage scale ``c``), updated in ``V``,
    back into its own arrays (its weight store ``U`` was updated in place)."""
    if law.kind == "nn":
        c = law.arrays[5]
        c[:] = V[len(V) - len(c) :]


@maybe_njit(error_model="numpy", cache=False)  # calls kinematics' kernel
def _sense(
    row: np.ndarray, q0, q1, q2, v0, v1, v2, fn, nx, ny, nz, fa, ax, ay, az, fb, bx, by, bz, X: np.ndarray
) -> None:
    """Log the measured state and the contact point's force; ``tau^_e = gain J(q)^T F`` into its
    columns.  ``F`` is summed as :func:`pipeline.sim.scenes.contact_force` sums one point (from 0.0,
    normal term, then the friction terms); the loop passes several points already summed as
    ``fn = 1, n = F`` and zero friction, which gives the same bits (and no contact as all zeros)."""
    fx = 0.0 + (fn * nx + fa * ax + fb * bx)
    fy = 0.0 + (fn * ny + fa * ay + fb * by)
    fz = 0.0 + (fn * nz + fa * az + fb * bz)
    row[9], row[10], row[11], row[12], row[13], row[14] = q0, q1, q2, v0, v1, v2
    row[21], row[22], row[23] = fx, fy, fz
    if fx != 0.0 or fy != 0.0 or fz != 0.0:  # Python's truth of a float: NaN counts as non-zero
        jacobian_transpose_into(row[9:12], fx, fy, fz, X[0], X[1:4], row[15:18])
    else:
        row[15], row[16], row[17] = 0.0, 0.0, 0.0


@maybe_njit(error_model="numpy")
def _actuate(k: int, row: np.ndarray, X: np.ndarray) -> tuple[tuple[float, float, float], int]:
    """Saturate the torque columns in place, check every ``check_every`` steps; ``(tau, status)``."""
    hi = X[4]
    lo = -hi
    for i in range(18, 21):
        v = row[i]
        v = lo if lo > v else v  # max(v, lo), then min(., hi), as Python's builtins pick
        row[i] = hi if hi < v else v
    t0, t1, t2 = row[18], row[19], row[20]
    status = OK
    if k % int(X[6]) == 0:
        max_error = X[5]
        ok = True
        for i in range(3):
            if not abs(row[i] - row[9 + i]) <= max_error:  # NaN fails too
                ok = False
        if not (ok and math.isfinite(0.0 + t0 + t1 + t2)):  # Python's sum() starts from 0
            status = DIVERGED
        elif X[7] != 0.0:
            for i in range(3):
                e = row[i] - row[9 + i]
                if e <= row[3 + i] or e >= row[6 + i]:
                    status = VIOLATED
    return (t0, t1, t2), status


_W = RUN_WIDTH
_P_WIDTH = 6 * 3 + 2 * 3 * 3  # pack_plan_terms of three joints
_C = N_CONSTANTS


def _pd_loop_step(
    k,
    q0,
    q1,
    q2,
    v0,
    v1,
    v2,
    fn,
    nx,
    ny,
    nz,
    fa,
    ax,
    ay,
    az,
    fb,
    bx,
    by,
    bz,
    F,
    I,
    V,
    U,  # noqa: E741
):
    row = F[k]
    _sense(row, q0, q1, q2, v0, v1, v2, fn, nx, ny, nz, fa, ax, ay, az, fb, bx, by, bz, V)
    pd_law_row(row[9:12], row[12:15], row[15:18], row[_W : _W + 9], V[_C : _C + 6], row[18:21])
    return _actuate(k, row, V)


def _nn_loop_step(
    k,
    q0,
    q1,
    q2,
    v0,
    v1,
    v2,
    fn,
    nx,
    ny,
    nz,
    fa,
    ax,
    ay,
    az,
    fb,
    bx,
    by,
    bz,
    F,
    I,
    V,
    U,  # noqa: E741
):
    row, ints = F[k], I[k]
    _sense(row, q0, q1, q2, v0, v1, v2, fn, nx, ny, nz, fa, ax, ay, az, fb, bx, by, bz, V)
    o = _W + _P_WIDTH
    n_p = 3 * 3 + 5  # the NN law's gains; its leakage scale c follows them
    nn_law_row(
        row[9:12],
        row[12:15],
        row[15:18],
        row[_W:o],
        ints[1:],
        row[o:],
        ints[0],
        U,
        V[_C + n_p : _C + n_p + 1],
        V[_C : _C + n_p],
        row[18:21],
    )
    return _actuate(k, row, V)


#: The fused step of each :class:`~idmp.control.kernels.CompiledLaw` kind; compiled once per process
#: (~0.5 s), not cached on disk, since they call the laws of another module (see ``maybe_njit``).
STEPS = {
    kind: maybe_njit(fn, error_model="numpy", cache=False)
    for kind, fn in (("pd", _pd_loop_step), ("nn", _nn_loop_step))
}


def fused_step(law: CompiledLaw, packed: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]):
    """The compiled step for ``law``: its entry point for exactly these argument types (compiled, not
    run, here).  Call it as ``step(k, q0, q1, q2, v0, v1, v2, fn, nx, ny, nz, fa, ax, ay, az, fb, bx,
    by, bz, F, I, V, U)`` with Python floats (the state, then one contact point's normal force and
    normal, and its two friction forces and directions) and the arrays of :func:`pack_run`; it
    returns ``((tau0, tau1, tau2), status)``."""
    return specialised(STEPS[law.kind], 0, *([0.0] * 18), *packed)
