"""Bare stepping along a run: its logged torques replayed open loop in the same world.

The cost of the physics alone for the motion a run made: the same arm (loop closed by its gear
constraints, dry friction in its joint motors) in the same scene, started in the same state and
commanded the same torques, with no state read, no contact query and no controller.  pybullet is
deterministic, so the replay retraces the run's joint trajectory bit for bit
(``tests/pipeline/sim/test_sim.py``);
``bench/bench_sim.py`` sets the loop's real-time factor against this one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pybullet as p

from pipeline.sim.phantom_kinematics import ArmGeometry
from pipeline.sim.placement import Placement
from pipeline.sim.scenes import WritingPlane
from pipeline.sim.world import close_world, commanded_plan, open_world


@dataclass
class Replay:
    """What :func:`replay` measured.

    Attributes
    ----------
    q : (T, 3) or None
        With ``record``: the joint angles before each step (what the run logged as ``q``).
    wall_time : float
        Wall seconds of the replay loop: per step one torque command and one ``stepSimulation``
        (plus the state read with ``record``).
    rtf : float
        Simulated seconds per wall second of that loop.
    """

    q: np.ndarray | None
    wall_time: float
    rtf: float


def replay(
    t: np.ndarray,
    x_plan: np.ndarray,
    scene: WritingPlane,
    tau: np.ndarray,
    *,
    placement: Placement = Placement(),
    dt: float = 1e-3,
    q0_offset: np.ndarray | None = None,
    solver_iterations: int = 10,
    record: bool = False,
) -> Replay:
    """Step the world of ``execute(t, x_plan, scene=..., ..., q0_offset=..., solver_iterations=...)`` with
    the torques ``tau`` (T, 3) that the run logged (``SimResult.tau``), open loop.

    The arguments that set the world must be those of the run, ``scene`` a fresh instance like the
    run's.  ``record`` also reads the joint angles before each step (for checks, not for timing).
    """
    geom = ArmGeometry.from_urdf()
    cp = commanded_plan(t, x_plan, scene, placement, dt, geom)
    q0 = cp.q[0] - (np.zeros(3) if q0_offset is None else np.asarray(q0_offset, dtype=float))
    torques = [tuple(row) for row in np.asarray(tau, dtype=float).tolist()]
    q = np.empty((len(torques), 3)) if record else None
    client, arm = open_world(scene, placement, dt, solver_iterations, geom, q0, cp.qd[0])
    try:
        body, joints, mode = arm.body, tuple(arm.joints), p.TORQUE_CONTROL
        command, step, read = p.setJointMotorControlArray, p.stepSimulation, p.getJointStates
        unused = (0.0,) * len(joints)  # as in pipeline.sim.loop: positional, ignored by TORQUE_CONTROL
        wall0 = time.perf_counter()
        if q is None:
            for tk in torques:
                command(body, joints, mode, unused, unused, tk, unused, unused, client)
                step(client)
        else:
            for k, tk in enumerate(torques):
                q[k] = [s[0] for s in read(body, joints, client)]
                command(body, joints, mode, unused, unused, tk, unused, unused, client)
                step(client)
        wall = time.perf_counter() - wall0
    finally:
        close_world(client)
    return Replay(q, wall, len(torques) * dt / wall if wall > 0 else float("inf"))
