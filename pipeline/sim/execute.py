"""Execute a planned pen-tip path on the simulated arm under torque control at 1 kHz.

The loop does as little as possible per step: one state read, the controller's (compiled) step, one
torque command, one physics step, and -- only where the plan is near the plane -- one contact query.
Everything that depends on the plan alone (inverse kinematics, the nominal model's ``M, C, G`` at
``q_d``, the RBF features along the plan) is computed before the loop; the executed Cartesian path
comes from the logged joint angles afterwards (vectorised forward kinematics).
"""

from __future__ import annotations

import gc
import math
import time
from dataclasses import dataclass, field

import numpy as np
import pybullet as p
from scipy.interpolate import CubicSpline

from idmp.control.controllers import Controller, DynamicsModel, Plan
from idmp.control.envelope import Envelope
from idmp.control.rbf import IncrementalRBF
from idmp.control.tracking_metrics import cartesian_rmse, outside_envelope, tracking_summary
from pipeline.sim.arm import GRAVITY, Arm, nominal_model
from pipeline.sim.kinematics import (
    ArmGeometry,
    UnreachableError,
    forward,
    jacobian_transpose_kernel,
    joint_plan,
)
from pipeline.sim.placement import Placement
from pipeline.sim.scenes import WritingPlane


@dataclass
class SimResult:
    """Everything a run produced (task frame for Cartesian quantities, SI units).

    Attributes
    ----------
    t : (T,)
        Sample times (s) of the executed part (``T <= len(plan)`` if the run stopped early).
    x_plan, x_cmd, x_exec : (T, 3)
        Planned (resampled to ``dt``), commanded (the plan with the scene's press depth applied on
        the plane) and executed pen-tip positions, task frame.  ``metrics`` compare ``x_exec`` with
        ``x_cmd``; ``metrics["cartesian_rmse_plan"]`` with ``x_plan``.
    q_d, q, e : (T, 3)
        Desired and measured joint angles, error ``q_d - q`` (rad).
    lower, upper : (T, 3)
        Envelope bounds ``-k1 v(t)``, ``k2 v(t)`` (rad).
    tau : (T, 3)
        Commanded torques after saturation (N m).
    contact_force : (T, 3)
        Force of the plane on the pen, world frame (N); zero where not queried.
    clearance : (K, 2)
        ``(time, min distance arm-obstacle)`` samples (m); empty without an obstacle.
    min_clearance : float
        Minimum of ``clearance`` (``inf`` without an obstacle).
    collisions : int
        Checked samples with any collision contact (arm-obstacle, or arm-table other than the tip).
    violated : bool
        Whether any joint error reached the envelope; ``violation_time`` the first time (or None).
    diverged : bool
        The run was stopped because the state became non-finite or the error exceeded ``max_error``.
    completed : bool
        The whole plan was executed.
    network : IncrementalRBF or None
        Copy of the controller's learned network (centres and weights) after the run.
    metrics : dict
        :func:`idmp.control.tracking_summary` of the run.
    controller : str
    wall_time, rtf : float
        Wall-clock seconds of the loop and real-time factor (simulated s per wall s).
    cpu_rtf : float
        Simulated s per CPU second of this process (insensitive to other processes on the machine).
    """

    t: np.ndarray
    x_plan: np.ndarray
    x_cmd: np.ndarray
    x_exec: np.ndarray
    q_d: np.ndarray
    q: np.ndarray
    e: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    tau: np.ndarray
    contact_force: np.ndarray
    clearance: np.ndarray
    min_clearance: float
    collisions: int
    violated: bool
    violation_time: float | None
    diverged: bool
    completed: bool
    network: IncrementalRBF | None
    controller: str
    wall_time: float
    rtf: float
    cpu_rtf: float
    metrics: dict = field(default_factory=dict)


def resample(
    t: np.ndarray, x: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Cubic-spline resampling of a plan onto a uniform ``dt`` grid, with its two derivatives."""
    t = np.asarray(t, dtype=float)
    spline = CubicSpline(t, np.asarray(x, dtype=float), axis=0)
    tt = t[0] + np.arange(int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1) * dt
    return tt, spline(tt), spline(tt, 1), spline(tt, 2)


def execute(
    t: np.ndarray,
    x_plan: np.ndarray,
    scene: WritingPlane,
    controller: Controller,
    *,
    placement: Placement = Placement(),
    dt: float = 1e-3,
    progress: bool = True,
    model: DynamicsModel | None = None,
    model_error: float = 0.2,
    model_seed: int = 0,
    envelope: Envelope | None = None,
    q0_offset: np.ndarray | None = None,
    tau_max: float = 2.0,
    stop_on_violation: bool = False,
    max_error: float = 0.5,
    check_every: int = 10,
    solver_iterations: int = 10,
) -> SimResult:
    """Run ``controller`` on the arm along the task-frame path ``x_plan(t)`` in ``scene``.

    Parameters
    ----------
    t, x_plan : (T,), (T, 3)
        Planned pen-tip path in the task frame (metres); resampled to ``dt`` by a cubic spline.
    scene : WritingPlane or ObstacleScene
        The environment (built fresh in a new pybullet DIRECT client for this run).
    controller : Controller
        A controller of :mod:`idmp.control`; NN controllers keep learning across calls through their
        ``network`` (pass a network learned on a previous skill to start from it).
    placement : Placement
        Task -> world transform.
    dt : float
        Control and physics period (s). Default 1e-3 (1 kHz).
    progress : bool
        Show a tqdm bar.
    model : DynamicsModel, optional
        Nominal model; default :func:`pipeline.sim.arm.nominal_model` ``(model_error, model_seed)``.
    model_error, model_seed : float, int
        Relative error of the nominal masses/inertias/COMs (default 0.2) and its sign seed.
    envelope : Envelope, optional
        Envelope to score against; default the controller's own, else ``Envelope()``.
    q0_offset : (3,), optional
        Initial joint error ``q(0) = q_d(0) - q0_offset`` (rad).
    tau_max : float
        Actuator saturation (N m). Default 2.0.
    stop_on_violation : bool
        End the run at the first envelope violation (checked every ``check_every`` steps).
    max_error : float
        A joint error beyond this (rad), or a non-finite state, counts as divergence and ends the run.
    check_every : int
        Steps between divergence/violation/collision/clearance checks. Default 10.
    solver_iterations : int
        pybullet constraint-solver iterations (contacts only; the arm itself is a reduced-coordinate
        multibody). Default 10.

    Returns
    -------
    SimResult

    Raises
    ------
    ValueError
        If a planned point is out of the arm's reach (before anything is simulated).
    """
    geom = ArmGeometry.from_urdf()
    tt, x_task, xd_task, xdd_task = resample(t, x_plan, dt)
    x_cmd = scene.command(x_task)
    try:
        q_d, qd_d, qdd_d = joint_plan(
            tt,
            placement.to_world(x_cmd),
            geom,
            xd=placement.vector_to_world(xd_task),
            xdd=placement.vector_to_world(xdd_task),
        )
    except UnreachableError as err:  # say it in the caller's frame and time too
        raise UnreachableError(
            f"plan sample {err.index} (t = {tt[err.index]:.3f} s, task-frame point "
            f"{np.round(x_cmd[err.index], 5).tolist()} m) is unreachable: {err}",
            err.index,
            err.point,
        ) from None
    contact = scene.contact_mask(x_cmd)
    plan = Plan(tt, q_d, qd_d, qdd_d)
    envelope = envelope or getattr(controller, "envelope", None) or Envelope()
    lower, upper = (np.broadcast_to(b, q_d.shape) for b in envelope.bounds(tt - tt[0]))

    own_model = model is None
    model = nominal_model(model_error, model_seed) if own_model else model
    client = p.connect(p.DIRECT)
    try:
        p.setGravity(*GRAVITY, physicsClientId=client)
        p.setTimeStep(dt, physicsClientId=client)
        p.setPhysicsEngineParameter(numSolverIterations=solver_iterations, physicsClientId=client)
        arm = Arm(client)
        scene.build(client, arm.body, arm.tip_link, geom.tip_radius, placement)
        q0 = q_d[0] - (np.zeros(3) if q0_offset is None else np.asarray(q0_offset, dtype=float))
        arm.reset(q0, qd_d[0])
        controller.prepare(plan, model)
        log = _run_loop(
            client,
            arm,
            scene,
            controller,
            plan,
            contact,
            geom,
            lower,
            upper,
            tau_max=tau_max,
            stop_on_violation=stop_on_violation,
            max_error=max_error,
            check_every=check_every,
            progress=progress,
        )
        controller.finish()
    finally:
        p.disconnect(client)
        if own_model:
            model.close()

    n = log["n"]
    q = log["q"][:n]
    e = q_d[:n] - q
    x_exec = placement.to_task(forward(q, geom)) if n else np.zeros((0, 3))
    lo, up = lower[:n], upper[:n]
    out = outside_envelope(e, lo, up)
    violated = bool(out.any())
    clearance = np.asarray(log["clearance"]).reshape(-1, 2)
    network = getattr(controller, "network", None)
    sim_time = n * dt
    metrics = tracking_summary(tt[:n], e, lo, up, x_exec, x_cmd[:n]) if n else {}
    if n:
        metrics["cartesian_rmse_plan"] = cartesian_rmse(x_exec, x_task[:n])
    return SimResult(
        t=tt[:n],
        x_plan=x_task[:n],
        x_cmd=x_cmd[:n],
        x_exec=x_exec,
        q_d=q_d[:n],
        q=q,
        e=e,
        lower=lo,
        upper=up,
        tau=log["tau"][:n],
        contact_force=log["force"][:n],
        clearance=clearance,
        min_clearance=float(clearance[:, 1].min()) if len(clearance) else float("inf"),
        collisions=log["collisions"],
        violated=violated,
        violation_time=float(tt[np.flatnonzero(out)[0]]) if violated else None,
        diverged=log["diverged"],
        completed=n == len(tt),
        network=network.copy() if network is not None else None,
        controller=getattr(controller, "name", type(controller).__name__),
        wall_time=log["wall"],
        rtf=sim_time / log["wall"] if log["wall"] > 0 else float("inf"),
        cpu_rtf=sim_time / log["cpu"] if log["cpu"] > 0 else float("inf"),
        metrics=metrics,
    )


def _run_loop(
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
    """The 1 kHz loop; returns the logs (only the first ``n`` rows are valid)."""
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
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=T, desc=f"sim {getattr(controller, 'name', '')}", unit="step", leave=False)
    step, torque, state, apply = p.stepSimulation, controller.torque, arm.state, arm.apply
    jtf, gain = jacobian_transpose_kernel, scene.estimate_gain
    lengths = np.array([geom.l1, geom.l2, geom.lp])
    jtf(np.zeros(3), (0.0, 0.0, 1.0), 1.0, lengths)  # compile before the clock starts
    in_band = contact.tolist()  # list indexing is cheaper than numpy's in the loop
    lo_sat, hi_sat = -float(tau_max), float(tau_max)
    gc_was_enabled = gc.isenabled()
    gc.disable()  # the loop allocates only short-lived objects; collector passes are pure jitter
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
        if gc_was_enabled:
            gc.enable()
    n = len(Q)
    if bar is not None:
        bar.update(n - bar.n)
        bar.close()
    q_log, tau_log = np.array(Q).reshape(-1, 3), np.array(TAU).reshape(-1, 3)
    if diverged:  # keep the samples before the first non-finite one, and drop the breaking sample
        bad = ~(np.isfinite(q_log).all(axis=1) & np.isfinite(tau_log).all(axis=1))
        n = int(np.argmax(bad)) if bad.any() else max(n - 1, 0)
    force = np.zeros((T, 3))
    for k, f in FORCE:
        force[k] = f
    return {
        "n": n,
        "q": q_log[:n],
        "tau": tau_log[:n],
        "force": force,
        "clearance": clearance,
        "collisions": collisions,
        "diverged": diverged,
        "wall": wall,
        "cpu": cpu,
    }
