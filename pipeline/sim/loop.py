"""The 1 kHz control loop of :func:`pipeline.sim.execute`.

Per step it does as little as possible: one state read, the contact query where the plan is near the
plane, the controller's step, one torque command, one physics step; every ``check_every`` steps the
collision (and clearance) queries.  With numba and a controller whose law compiles
(:meth:`~idmp.control.controllers.Controller.compiled_law`) the controller's step, the force estimate,
saturation, logging and checks are one compiled call (:mod:`pipeline.sim.loop_kernel`); computed
torque, whose law needs the nominal model's inverse dynamics at the measured state, is two compiled
calls around that one pybullet call, where the model is a :class:`~pipeline.sim.arm.RigidBodyModel`
(or a :class:`~pipeline.sim.plan_cache.PlanTermsCache` of one).  Otherwise the controller's
:meth:`~idmp.control.controllers.Controller.torque` is called at every step around the same Python.
Both give the same logs, bit for bit.
"""

from __future__ import annotations

import gc
import math
import time
from functools import partial

import numpy as np
import pybullet as p

from idmp.control._jit import HAVE_NUMBA
from idmp.control.controllers import Controller, Plan
from idmp.control.kernels import CompiledLaw, LawKind
from pipeline.sim.arm import Arm, RigidBodyModel
from pipeline.sim.loop_kernel import (
    COLUMNS,
    DIVERGED,
    TREE_JOINTS,
    fused_fold,
    fused_step,
    pack_run,
    run_constants,
    run_table,
    unpack_run,
)
from pipeline.sim.phantom_kinematics import ArmGeometry, jacobian_transpose_kernel
from pipeline.sim.plan_cache import PlanTermsCache
from pipeline.sim.scenes import WritingPlane, contact_force


def run_loop(
    client: int,
    arm: Arm,
    scene: WritingPlane,
    controller: Controller,
    plan: Plan,
    contact: np.ndarray,
    geom: ArmGeometry,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    tau_max: float,
    stop_on_violation: bool,
    max_error: float,
    check_every: int,
    progress: bool,
) -> dict:
    """The 1 kHz loop; returns the logs (only the first ``n`` rows are valid).

    With numba and a controller whose law compiles (:meth:`Controller.compiled_law`), each step is the
    pybullet calls and one fused kernel (:mod:`pipeline.sim.loop_kernel`; two around the nominal
    model's inverse dynamics for computed torque); otherwise the controller's :meth:`Controller.torque`
    is called at every step.  Both give the same logs, bit for bit.
    """
    if check_every < 1:
        raise ValueError(f"check_every must be a positive number of steps, not {check_every}")
    law, nominal = _fusable(controller, arm)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(plan.t), desc=f"sim {getattr(controller, 'name', '')}", unit="step", leave=False)
    run = partial(_fused_loop, nominal=nominal) if law is not None else _generic_loop
    gc_was_enabled = gc.isenabled()
    gc.disable()  # the loop allocates only short-lived objects; collector passes are pure jitter
    try:
        log = run(
            client,
            arm,
            scene,
            law if law is not None else controller,
            plan,
            contact,
            geom,
            lower,
            upper,
            tau_max=tau_max,
            stop_on_violation=stop_on_violation,
            max_error=max_error,
            check_every=check_every,
            bar=bar,
        )
    finally:
        if gc_was_enabled:
            gc.enable()
    if bar is not None:
        bar.update(log["n"] - bar.n)
        bar.close()
    n, q_log, tau_log = log["n"], log["q"], log["tau"]
    if log["diverged"]:  # keep the samples before the first non-finite one, and drop the breaking sample
        bad = ~(np.isfinite(q_log).all(axis=1) & np.isfinite(tau_log).all(axis=1))
        n = int(np.argmax(bad)) if bad.any() else max(n - 1, 0)
    log.update(n=n, q=q_log[:n], tau=tau_log[:n])
    return log


def _fusable(controller: Controller, arm: Arm) -> tuple[CompiledLaw | None, RigidBodyModel | None]:
    """The controller's law if the fused loop can run it, else ``None``; for computed torque also the
    nominal model whose inverse dynamics the loop then calls in the controller's place."""
    law = controller.compiled_law() if HAVE_NUMBA and len(arm.joints) == 3 else None
    if law is None or law.kind is not LawKind.ct:
        return law, None
    nominal = _pybullet_model(getattr(controller, "model", None))
    return (law, nominal) if nominal is not None else (None, None)


def _pybullet_model(model) -> RigidBodyModel | None:
    """``model``, or the model a :class:`PlanTermsCache` wraps, if its inverse dynamics is
    :meth:`RigidBodyModel.inverse_dynamics` on a tree the kernels fold as numpy does: one pybullet call
    the loop can make itself.  ``None`` for anything else (the loop calls ``torque``).

    The kernels' folds are checked to be numpy's bit for bit for a closure map of :data:`TREE_JOINTS`
    rows with entries 0 and +-1 (exact products; ``tests/pipeline/sim/test_sim.py``), so only such a map is
    fused.
    """
    if isinstance(model, PlanTermsCache) and type(model).inverse_dynamics is PlanTermsCache.inverse_dynamics:
        model = model.model
    if not (
        isinstance(model, RigidBodyModel)
        and type(model).inverse_dynamics is RigidBodyModel.inverse_dynamics
        and model.client >= 0
        and model.structure.S.shape == (TREE_JOINTS, 3)
        and np.isin(model.structure.S, (-1.0, 0.0, 1.0)).all()
    ):
        return None
    return model


def _fused_loop(
    client: int,
    arm: Arm,
    scene: WritingPlane,
    law: CompiledLaw,
    plan: Plan,
    contact: np.ndarray,
    geom: ArmGeometry,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    tau_max: float,
    stop_on_violation: bool,
    max_error: float,
    check_every: int,
    bar,
    nominal: RigidBodyModel | None = None,
) -> dict:
    """Per step: one state read, the contact query in the band, one kernel call, one torque command, one
    physics step; every ``check_every`` steps the collision (and clearance) queries.

    Computed torque (``nominal``, the controller's model) adds the nominal model's inverse dynamics at
    the measured state and a second kernel call between the kernel call and the torque command.
    """
    T = len(plan.t)
    R = run_table(plan.q, lower, upper)  # the checks' inputs and the log (loop_kernel.COLUMNS)
    X = run_constants(
        scene.estimate_gain, geom, float(tau_max), float(max_error), check_every, stop_on_violation
    )
    ct = nominal is not None
    closure = nominal.structure.S if ct else None
    F, I, V, U = packed = pack_run(law, R, X, closure)  # noqa: E741  (four arrays per call, not nine)
    kernel = fused_step(law, packed)  # compiled before the clock starts
    if ct:
        fold = fused_fold(packed)
        # as RigidBodyModel.inverse_dynamics calls it, positionally: flags (pybullet's default 0), then
        # the nominal model's own client
        dynamics, nominal_body, nominal_cid = p.calculateInverseDynamics, nominal.body, nominal.client
    body, joints, cid, torque_mode = arm.body, tuple(arm.joints), client, p.TORQUE_CONTROL
    # positional arguments skip pybullet's keyword parsing; up to physicsClientId they include target
    # positions, velocities and gains, which TORQUE_CONTROL checks for length and then ignores
    unused = (0.0,) * len(joints)
    read, command, step = p.getJointStates, p.setJointMotorControlArray, p.stepSimulation
    contacts = p.getContactPoints
    pen, table, tip, _, _ = scene.tip_contact_query()
    collisions_now, clearance_now = scene.collisions, scene.clearance
    in_band, times = contact.tolist(), plan.t.tolist()  # list indexing is cheaper than numpy's
    has_obstacle = scene.obstacle is not None
    clearance: list[tuple[float, float]] = []
    collisions, diverged, n = 0, False, T
    wall0, cpu0 = time.perf_counter(), time.process_time()
    try:
        for k in range(T):
            (q0, v0, _, _), (q1, v1, _, _), (q2, v2, _, _) = read(body, joints, cid)
            if in_band[k]:
                # from the last step (a one-sample-delayed force sensor); the kernel sums the force
                points = contacts(pen, table, tip, -1, cid)
                if len(points) == 1:  # the pen on the plane: one point
                    ((_, _, _, _, _, _, _, (nx, ny, nz), _, fn, fa, (ax, ay, az), fb, (bx, by, bz)),) = points
                else:  # none, or several: summed here, passed as a unit normal force, no friction
                    (nx, ny, nz), fn = contact_force(points), 1.0
                    fa = ax = ay = az = fb = bx = by = bz = 0.0
                out = kernel(
                    k, q0, q1, q2, v0, v1, v2, fn, nx, ny, nz, fa, ax, ay, az, fb, bx, by, bz, F, I, V, U
                )
            else:
                out = kernel(
                    k, q0, q1, q2, v0, v1, v2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                    F, I, V, U,
                )  # fmt: skip
            if ct:  # out: the tree's angles, velocities and commanded accelerations
                positions, velocities, accelerations = out
                t0, t1, t2, t3, t4 = dynamics(
                    nominal_body, positions, velocities, accelerations, 0, nominal_cid
                )
                out = fold(k, t0, t1, t2, t3, t4, F, V)
            tau, status = out
            command(body, joints, torque_mode, unused, unused, tau, unused, unused, cid)
            step(cid)
            if status:  # only ever set on a check step
                diverged, n = status == DIVERGED, k + 1
                break
            if k % check_every == 0:
                collisions += collisions_now() > 0
                if has_obstacle:
                    clearance.append((times[k], clearance_now()))
                if bar is not None and k % (100 * check_every) == 0:
                    bar.update(k - bar.n)
    finally:
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        unpack_run(law, V)
    return {
        "n": n,
        "q": np.ascontiguousarray(F[:n, COLUMNS["q"]]),
        "tau": np.ascontiguousarray(F[:n, COLUMNS["tau"]]),
        "force": np.ascontiguousarray(F[:, COLUMNS["force"]]),
        "clearance": clearance,
        "collisions": collisions,
        "diverged": diverged,
        "wall": wall,
        "cpu": cpu,
    }


def _generic_loop(
    client: int,
    arm: Arm,
    scene: WritingPlane,
    controller: Controller,
    plan: Plan,
    contact: np.ndarray,
    geom: ArmGeometry,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    tau_max: float,
    stop_on_violation: bool,
    max_error: float,
    check_every: int,
    bar,
) -> dict:
    """The loop around :meth:`Controller.torque` (no numba, or a law that cannot be fused)."""
    T = len(plan.t)
    # appends to lists are cheaper than numpy item assignment in the loop; arrays are built after it
    Q: list[np.ndarray] = []
    TAU: list[list[float]] = []
    FORCE: list[tuple[int, tuple[float, float, float]]] = []
    zero = np.zeros(3)
    clearance: list[tuple[float, float]] = []
    collisions = 0
    diverged = False
    has_obstacle = scene.obstacle is not None
    step, torque, state, apply = p.stepSimulation, controller.torque, arm.state, arm.apply
    jtf, gain = jacobian_transpose_kernel, scene.estimate_gain
    lengths = np.array([geom.l1, geom.l2, geom.lp])
    jtf(np.zeros(3), (0.0, 0.0, 1.0), 1.0, lengths)  # compile before the clock starts
    in_band = contact.tolist()  # list indexing is cheaper than numpy's in the loop
    lo_sat, hi_sat = -float(tau_max), float(tau_max)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    try:
        for k in range(T):
            q, qd = state()
            if in_band[k]:
                f = scene.tip_force()  # from the last step: a one-sample-delayed force sensor
                FORCE.append((k, f))
                tau_e_hat = jtf(q, f, gain, lengths) if (f[0] or f[1] or f[2]) else zero
            else:
                tau_e_hat = zero
            tau = torque(k, q, qd, tau_e_hat).tolist()
            if max(tau) > hi_sat or min(tau) < lo_sat:  # saturate only when needed: the rare case
                tau = [min(max(v, lo_sat), hi_sat) for v in tau]
            apply(tau)
            step(physicsClientId=client)
            Q.append(q)
            TAU.append(tau)
            if k % check_every == 0:
                e = plan.q[k] - q
                # written so that NaN fails the test too
                if not (float(np.max(np.abs(e))) <= max_error and math.isfinite(sum(tau))):
                    diverged = True
                    break
                if stop_on_violation and np.any((e <= lower[k]) | (e >= upper[k])):
                    break
                collisions += scene.collisions() > 0
                if has_obstacle:
                    clearance.append((float(plan.t[k]), scene.clearance()))
                if bar is not None and k % (100 * check_every) == 0:
                    bar.update(k - bar.n)
    finally:
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    force = np.zeros((T, 3))
    for k, f in FORCE:
        force[k] = f
    return {
        "n": len(Q),
        "q": np.array(Q).reshape(-1, 3),
        "tau": np.array(TAU).reshape(-1, 3),
        "force": force,
        "clearance": clearance,
        "collisions": collisions,
        "diverged": diverged,
        "wall": wall,
        "cpu": cpu,
    }
