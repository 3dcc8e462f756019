"""Execute a planned pen-tip path on the simulated arm under torque control at 1 kHz.

The loop (:mod:`pipeline.sim.loop`) does as little as possible per step: the pybullet calls (one state
read, one contact query only where the plan is near the plane, one torque command, one physics step)
and one compiled kernel call (force estimate, control law, saturation, log, checks).  Everything that
depends on the plan alone (inverse kinematics, the nominal model's ``M, C, G`` at ``q_d``, the
envelope, the RBF features along the plan and their active sets) is computed before the loop; the
executed Cartesian path comes from the logged joint angles afterwards (vectorised forward kinematics).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from idmp.control.controllers import Controller, DynamicsModel, Plan
from idmp.control.envelope import Envelope
from idmp.control.rbf import IncrementalRBF
from idmp.control.tracking_metrics import cartesian_rmse, outside_envelope, tracking_summary
from pipeline.sim.arm import nominal_model
from pipeline.sim.loop import run_loop
from pipeline.sim.phantom_kinematics import ArmGeometry, forward
from pipeline.sim.placement import Placement
from pipeline.sim.scenes import WritingPlane
from pipeline.sim.world import CommandedPlan, close_world, commanded_plan, open_world, resample

__all__ = ["SimResult", "execute", "resample"]  # resample: re-exported from pipeline.sim.world


@dataclass(kw_only=True)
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


def execute(
    t: np.ndarray,
    x_plan: np.ndarray,
    *,
    scene: WritingPlane,
    controller: Controller,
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
    commanded: CommandedPlan | None = None,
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
    commanded : CommandedPlan, optional
        ``commanded_plan(t, x_plan, scene, placement, dt, ...)`` (:mod:`pipeline.sim.world`) if the
        caller has it: executing one plan with several controllers, it is computed once, not per run.

    Returns
    -------
    SimResult

    Raises
    ------
    ValueError
        If a planned point is out of the arm's reach (before anything is simulated).
    """
    geom = ArmGeometry.from_urdf()
    cp = commanded if commanded is not None else commanded_plan(t, x_plan, scene, placement, dt, geom)
    tt, x_task, x_cmd, q_d = cp.t, cp.x_task, cp.x_cmd, cp.q
    contact = scene.contact_mask(x_cmd)
    plan = Plan(tt, q_d, cp.qd, cp.qdd)
    envelope = envelope or getattr(controller, "envelope", None) or Envelope()
    lower, upper = (np.broadcast_to(b, q_d.shape) for b in envelope.bounds(tt - tt[0]))

    own_model = model is None
    model = nominal_model(model_error, model_seed) if own_model else model
    q0 = q_d[0] - (np.zeros(3) if q0_offset is None else np.asarray(q0_offset, dtype=float))
    client = None
    try:
        client, arm = open_world(scene, placement, dt, solver_iterations, geom, q0, cp.qd[0])
        controller.prepare(plan, model)
        log = run_loop(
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
        if client is not None:
            close_world(client)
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
