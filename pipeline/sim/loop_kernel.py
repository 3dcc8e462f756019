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

Computed torque (``LawKind.ct``) needs the nominal model's inverse dynamics at the measured state, a
pybullet call, between steps 2 and 3: its step is two kernels around that call.  The first
(:func:`fused_step`) does step 1, the acceleration command ``a`` of
:func:`~idmp.control.kernels.ct_command_row` and the tree coordinates ``S q, S q', S a`` the call
takes; the second (:func:`fused_fold`) folds the call's tree torques, ``S^T tau_tree - tau^_e``, and
does steps 3-5.  As :meth:`~pipeline.sim.arm.RigidBodyModel.inverse_dynamics` forms them, bit for bit:
each product with ``S`` is summed onto ``0.0`` in index order, the order numpy's matrix-vector
products (BLAS) give for this arm's ``S`` (entries 0 and +-1; checked in ``tests/pipeline/sim/test_sim.py``).

numba unboxes every array argument on every call (~50 ns each), so a step takes four arrays whatever
the law (:func:`pack_run`): one float table with a row per step (the run table of :func:`run_table`,
then the law's per-step columns), one integer table (the NN law's active centres), one vector of
constants (:func:`run_constants`, then the law's gains and mutable scalars, and for computed torque
the closure map ``S``) and the NN law's weight store.
"""

from __future__ import annotations

import math

import numpy as np

from idmp.control._jit import maybe_njit, specialised
from idmp.control.kernels import CompiledLaw, LawKind, ct_command_row, nn_law_row, pd_law_row
from pipeline.sim.phantom_kinematics import ArmGeometry, jacobian_transpose_into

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
#: Movable joints of the arm's tree, the length of the tree coordinates the computed-torque kernels
#: pass to and take from pybullet (fixed: numba returns them as tuples of a compile-time length).
TREE_JOINTS = 5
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
    law: CompiledLaw, R: np.ndarray, X: np.ndarray, closure: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The four arrays a fused step takes for ``law``: ``(F, I, V, U)``.

    ``F`` is the run table ``R`` (its :data:`COLUMNS` first) with the law's per-step float columns
    appended, ``I`` the law's per-step integers, ``V`` the run constants ``X`` then the law's
    constants and mutable scalars, ``U`` the NN law's weight store itself (updated in place).
    :func:`unpack_run` writes the scalars the law updated back into its arrays.  Computed torque
    also takes the nominal model's ``closure`` map ``S`` (:data:`TREE_JOINTS`, 3), appended to ``V``
    row by row; its ``F`` ends with three columns for the acceleration command of each step.
    """
    if law.kind is LawKind.nn:
        P, SI, SN, SV, U, c, p = law.arrays
        F = np.hstack([R, P, SV])
        I = np.ascontiguousarray(np.hstack([SN.reshape(-1, 1), SI]), dtype=np.int64)  # noqa: E741
        V = np.concatenate([X, p, c])
    elif law.kind is LawKind.pd:
        D, g = law.arrays
        F = np.hstack([R, D])
        I, U = np.zeros((1, 1), dtype=np.int64), np.zeros((1, 3))  # noqa: E741  (unused by the PD step)
        V = np.concatenate([X, g])
    elif law.kind is LawKind.ct:
        D, g = law.arrays
        if closure is None or np.shape(closure) != (TREE_JOINTS, 3):
            raise ValueError(f"computed torque's fused step needs a ({TREE_JOINTS}, 3) closure map")
        F = np.hstack([R, D, np.zeros((len(R), 3))])
        I, U = np.zeros((1, 1), dtype=np.int64), np.zeros((1, 3))  # noqa: E741  (unused)
        V = np.concatenate([X, g, np.asarray(closure, dtype=float).ravel()])
    else:
        raise ValueError(f"no fused step for a law of kind {law.kind!r}")
    return np.ascontiguousarray(F, dtype=float), I, np.ascontiguousarray(V, dtype=float), U


def unpack_run(law: CompiledLaw, V: np.ndarray) -> None:
    """After the loop: the law's mutable scalars (the NN law's leakage scale ``c``), updated in ``V``,
    back into its own arrays (its weight store ``U`` was updated in place)."""
    if law.kind is LawKind.nn:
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


@maybe_njit(error_model="numpy")
def _tree(S: np.ndarray, x0: float, x1: float, x2: float) -> tuple[float, float, float, float, float]:
    """``S x`` of the row-major (5, 3) ``S``, each row summed onto ``0.0`` in index order (see the
    module docstring); a tuple, which pybullet takes as it is."""
    return (
        0.0 + S[0] * x0 + S[1] * x1 + S[2] * x2,
        0.0 + S[3] * x0 + S[4] * x1 + S[5] * x2,
        0.0 + S[6] * x0 + S[7] * x1 + S[8] * x2,
        0.0 + S[9] * x0 + S[10] * x1 + S[11] * x2,
        0.0 + S[12] * x0 + S[13] * x1 + S[14] * x2,
    )


_CT_S = _C + 6  # where S starts in V, after the gains Kp, Kd


def _ct_loop_step(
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
    a = row[_W + 9 : _W + 12]
    ct_command_row(row[9:12], row[12:15], row[_W : _W + 9], V[_C:_CT_S], a)
    S = V[_CT_S : _CT_S + 3 * TREE_JOINTS]
    return _tree(S, q0, q1, q2), _tree(S, v0, v1, v2), _tree(S, a[0], a[1], a[2])


def _ct_fold_step(k, t0, t1, t2, t3, t4, F, V):
    row, S = F[k], V[_CT_S : _CT_S + 3 * TREE_JOINTS]
    for i in range(3):  # S^T tau_tree, summed onto 0.0 in index order, then - tau^_e
        fold = 0.0 + S[i] * t0 + S[3 + i] * t1 + S[6 + i] * t2 + S[9 + i] * t3 + S[12 + i] * t4
        row[18 + i] = fold - row[15 + i]
    return _actuate(k, row, V)


#: The fused step of each :class:`~idmp.control.kernels.CompiledLaw` kind (computed torque's first
#: half); compiled once per process, not cached on disk, since they call the laws of another
#: module (see ``maybe_njit``).
STEPS = {
    kind: maybe_njit(fn, error_model="numpy", cache=False)
    for kind, fn in ((LawKind.pd, _pd_loop_step), (LawKind.nn, _nn_loop_step), (LawKind.ct, _ct_loop_step))
}
_ct_fold = maybe_njit(_ct_fold_step, error_model="numpy", cache=False)


def fused_step(law: CompiledLaw, packed: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]):
    """The compiled step for ``law``: its entry point for exactly these argument types (compiled, not
    run, here).  Call it as ``step(k, q0, q1, q2, v0, v1, v2, fn, nx, ny, nz, fa, ax, ay, az, fb, bx,
    by, bz, F, I, V, U)`` with Python floats (the state, then one contact point's normal force and
    normal, and its two friction forces and directions) and the arrays of :func:`pack_run`; it
    returns ``((tau0, tau1, tau2), status)``, for computed torque (``LawKind.ct``) the tree coordinates
    ``(S q, S q', S a)`` instead, three tuples of :data:`TREE_JOINTS` floats, for the nominal model's
    inverse dynamics and :func:`fused_fold`."""
    return specialised(STEPS[law.kind], 0, *([0.0] * 18), *packed)


def fused_fold(packed: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]):
    """Computed torque's second kernel for these arrays of :func:`pack_run` (compiled, not run, here):
    ``fold(k, t0, t1, t2, t3, t4, F, V)`` with the nominal model's tree torques ``t`` at step ``k``
    folds them onto the actuated joints, subtracts ``tau^_e``, saturates, logs and checks; it returns
    ``((tau0, tau1, tau2), status)`` as :func:`fused_step` does for the other laws."""
    F, _, V, _ = packed
    return specialised(_ct_fold, 0, *([0.0] * TREE_JOINTS), F, V)
