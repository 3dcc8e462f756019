"""The world of one run: the commanded joint plan and a fresh pybullet client with the arm in its scene.

:func:`pipeline.sim.execute` and :func:`pipeline.sim.replay.replay` start from the same two pieces, so
a replay steps exactly the world that the run stepped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p
from scipy.interpolate import CubicSpline

from pipeline.sim.arm import GRAVITY, Arm
from pipeline.sim.phantom_kinematics import ArmGeometry, UnreachableError, joint_plan
from pipeline.sim.placement import Placement
from pipeline.sim.scenes import WritingPlane


def resample(
    t: np.ndarray, x: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Cubic-spline resampling of a plan onto a uniform ``dt`` grid, with its two derivatives."""
    t = np.asarray(t, dtype=float)
    spline = CubicSpline(t, np.asarray(x, dtype=float), axis=0)
    tt = t[0] + np.arange(int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1) * dt
    return tt, spline(tt), spline(tt, 1), spline(tt, 2)


@dataclass(frozen=True)
class CommandedPlan:
    """A task-frame plan on the ``dt`` grid, as commanded in a scene, and its joint trajectory.

    Attributes
    ----------
    t : (T,)
    x_task, x_cmd : (T, 3)
        Resampled plan and commanded path (the scene's press depth applied), task frame.
    q, qd, qdd : (T, 3)
        ``q_d, q_d', q_d''`` of ``x_cmd``.
    """

    t: np.ndarray
    x_task: np.ndarray
    x_cmd: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def commanded_plan(
    t: np.ndarray, x_plan: np.ndarray, scene: WritingPlane, placement: Placement, dt: float, geom: ArmGeometry
) -> CommandedPlan:
    """Resample ``x_plan(t)`` to ``dt``, apply the scene's command, solve the joint trajectory.

    Raises
    ------
    UnreachableError
        Naming the sample, its time and task-frame point, if one is out of the arm's reach.
    """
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
    return CommandedPlan(tt, x_task, x_cmd, q_d, qd_d, qdd_d)


#: Emptied clients of this process, for the next world: connecting a DIRECT client costs about ten times
#: as much as emptying one with ``resetSimulation``, and a world built in an emptied client steps exactly
#: as one built in a new client (tests/pipeline/sim/test_sim.py).
_SPARE_CLIENTS: list[int] = []
#: Emptied clients kept at most (one per world open at a time; a run opens one).
MAX_SPARE_CLIENTS = 2


def _client() -> int:
    while _SPARE_CLIENTS:
        client = _SPARE_CLIENTS.pop()
        if p.isConnected(physicsClientId=client):
            return client
    return p.connect(p.DIRECT)


def close_world(client: int) -> None:
    """Done with a world of :func:`open_world`: empty its client and keep it for the next world of this
    process (or disconnect it when enough are kept)."""
    if not p.isConnected(physicsClientId=client):
        return
    if len(_SPARE_CLIENTS) >= MAX_SPARE_CLIENTS:
        p.disconnect(physicsClientId=client)
        return
    p.resetSimulation(physicsClientId=client)
    _SPARE_CLIENTS.append(client)


def open_world(
    scene: WritingPlane,
    placement: Placement,
    dt: float,
    solver_iterations: int,
    geom: ArmGeometry,
    q0: np.ndarray,
    qd0: np.ndarray,
) -> tuple[int, Arm]:
    """A DIRECT client stepping at ``dt``, the arm in ``scene`` at ``(q0, qd0)``; the caller hands the
    client back with :func:`close_world`.

    ``resetSimulation`` keeps the time step and resets gravity and the solver's iterations, so all three
    are set here, as on a new client."""
    client = _client()
    try:
        p.setGravity(*GRAVITY, physicsClientId=client)
        p.setTimeStep(dt, physicsClientId=client)
        p.setPhysicsEngineParameter(numSolverIterations=solver_iterations, physicsClientId=client)
        arm = Arm(client)
        scene.build(client, arm.body, arm.tip_link, geom.tip_radius, placement)
        arm.reset(q0, qd0)
    except BaseException:
        close_world(client)
        raise
    return client, arm
