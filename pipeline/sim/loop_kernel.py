"""One compiled call per control step: force estimate, control law, saturation, log and checks fused.

The 1 kHz loop of :func:`pipeline.sim.execute` reads the state and (in the contact band) the contact
force from pybullet, makes one call into a kernel of this module, commands the torque it returns and
steps the physics.  The kernel does, in this order and with the floating-point operations the
per-step Python did before (so every logged value is unchanged, bit for bit):

1. the contact-torque estimate ``tau^_e = gain J(q)^T F`` (zero when the force is zero),
2. the controller's law (:mod:`idmp.control.kernels`, from
   :meth:`~idmp.control.controllers.Controller.compiled_law`),
3. the actuator saturation to ``+-tau_max`` (``min(max(tau, lo), hi)`` as Python's builtins pick),
4. one row of the run table: ``q, q', tau^_e, tau, F`` (:data:`COLUMNS`),
5. every ``check_every`` steps the divergence and (optional) envelope checks; the returned status
   says whether the run must stop after this step (:data:`DIVERGED`, :data:`VIOLATED`).

numba unboxes every array argument on every call (~50 ns each), so what the loop adds travels in two
arrays: the run table (:func:`run_table`: per step the checks' inputs ``q_d``, envelope bounds, and
the log) and the run constants (:func:`run_constants`).
"""

from __future__ import annotations

import math

import numpy as np

from idmp.control._jit import maybe_njit, specialised
from idmp.control.kernels import CompiledLaw, nn_law, pd_law
from pipeline.sim.kinematics import ArmGeometry, jacobian_transpose_kernel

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


@maybe_njit(error_model="numpy", cache=False)  # calls kinematics' kernel
def _sense(row: np.ndarray, q0, q1, q2, v0, v1, v2, fx, fy, fz, X: np.ndarray) -> None:
    """Log the measured state and force; ``tau^_e = gain J(q)^T F`` into its columns."""
    row[9], row[10], row[11], row[12], row[13], row[14] = q0, q1, q2, v0, v1, v2
    row[21], row[22], row[23] = fx, fy, fz
    if fx != 0.0 or fy != 0.0 or fz != 0.0:  # Python's truth of a float: NaN counts as non-zero
        te = jacobian_transpose_kernel(row[9:12], (fx, fy, fz), X[0], X[1:4])
        row[15], row[16], row[17] = te[0], te[1], te[2]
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


def _pd_loop_step(k, q0, q1, q2, v0, v1, v2, fx, fy, fz, R, X, D, g):
    row = R[k]
    _sense(row, q0, q1, q2, v0, v1, v2, fx, fy, fz, X)
    pd_law(k, row[9:12], row[12:15], row[15:18], D, g, row[18:21])
    return _actuate(k, row, X)


def _nn_loop_step(k, q0, q1, q2, v0, v1, v2, fx, fy, fz, R, X, P, SI, SN, SV, U, c, p):
    row = R[k]
    _sense(row, q0, q1, q2, v0, v1, v2, fx, fy, fz, X)
    nn_law(k, row[9:12], row[12:15], row[15:18], P, SI, SN, SV, U, c, p, row[18:21])
    return _actuate(k, row, X)


#: The fused step of each :class:`~idmp.control.kernels.CompiledLaw` kind; compiled once per process
#: (~0.5 s), not cached on disk, since they call the laws of another module (see ``maybe_njit``).
STEPS = {
    kind: maybe_njit(fn, error_model="numpy", cache=False)
    for kind, fn in (("pd", _pd_loop_step), ("nn", _nn_loop_step))
}


def fused_step(law: CompiledLaw, R: np.ndarray, X: np.ndarray):
    """The compiled step for ``law``: its entry point for exactly these argument types (compiled, not
    run, here).  Call it as ``step(k, q0, q1, q2, v0, v1, v2, fx, fy, fz, R, X, *law.arrays)`` with
    Python floats; it returns ``((tau0, tau1, tau2), status)``."""
    return specialised(STEPS[law.kind], 0, *([0.0] * 9), R, X, *law.arrays)
