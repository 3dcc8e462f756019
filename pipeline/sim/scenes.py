"""Scenes: the writing plane the pen touches, and the height-adjustable obstacle of experiment 3.

Contact with the plane is compliant (pybullet ``contactStiffness`` / ``contactDamping``) with Coulomb
friction, so the pen tip feels a real force ``F_e`` and the arm a real ``tau_e = J^T F_e`` (31).  The
controller gets an *estimate* ``F^_e = (1 + force_error) F_e`` of the previous step's measured force,
so ``tau_e - tau^_e`` is non-zero, as (32) assumes.

The pen tip's end-effector point is the centre of its collision sphere (radius ``r`` from the URDF);
the table top is drawn ``r`` below the task plane so that the pen touches when the tip point is at
``z = 0``.  The obstacle keeps the task-frame geometry of :mod:`pipeline.geometry.obstacle` (cubes
on ``z in [0, 0.02 h]``, the lip on top): that module is the one source of the experiment-3 numbers
(the demonstration generator uses it too); the names below are views of it kept for callers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from pipeline.geometry.obstacle import OBSTACLE, obstacle_boxes
from pipeline.sim.placement import Placement

CUBE_SIZE = OBSTACLE.cube
OBSTACLE_X = OBSTACLE.obstacle_x
OBSTACLE_Y = (-OBSTACLE.cube / 2, OBSTACLE.cube / 2)
LIP_SIZE = OBSTACLE.lip_size  # x, y, thickness; centred on the cubes' footprint, on top
START = OBSTACLE.start
TARGETS = tuple(tuple(float(v) for v in np.round(g, 6)) for g in OBSTACLE.targets())


def obstacle_top(n_blocks: int) -> float:
    """Height of the lip's top surface over the table (task z)."""
    return OBSTACLE.top(n_blocks)


def contact_force(points: tuple) -> tuple[float, float, float]:
    """Total force on body A of ``p.getContactPoints`` rows (world frame, N): per point the normal
    force along ``contactNormalOnB`` (B to A) and the two friction forces along their directions."""
    fx = fy = fz = 0.0  # scalar sums: this runs every step while writing
    for c in points:
        _, _, _, _, _, _, _, (nx, ny, nz), _, fn, fa, (ax, ay, az), fb, (bx, by, bz) = c
        fx += fn * nx + fa * ax + fb * bx
        fy += fn * ny + fa * ay + fb * by
        fz += fn * nz + fa * az + fb * bz
    return fx, fy, fz


@dataclass
class WritingPlane:
    """The table / writing plane.

    Parameters
    ----------
    stiffness : float
        Contact stiffness (N/m). Default 2000.
    damping : float
        Contact damping (N s/m). Default 20.
    friction : float
        Coulomb friction coefficient pen/plane. Default 0.2.
    force_error : float
        Relative error of the controller's contact-force estimate ``F^_e = (1 + force_error) F_e``.
        Default -0.2 (the sensor reads 20 % low).  An *over*-estimate turns the compensation
        ``-tau^_e`` into a negative spring of stiffness ``force_error * stiffness`` at the pen tip;
        once that exceeds the arm's own Cartesian stiffness (~100 N/m here) the pen is driven
        through the plane (seen with +0.3), so over-estimates must stay below ~0.05.
    press_depth : float
        Plan samples on the plane (task ``z <= contact_tol``) are commanded this far below it, so
        that the pen keeps touching while writing (m). Default 5e-4.
    contact_tol : float
        A plan sample within this height of the plane counts as "on the plane" (m). Default 1e-4.
    contact_band : float
        The contact force is measured only for plan samples below this height (m); elsewhere the pen
        cannot touch the plane and the query is skipped. Default 5e-3.
    press_ramp : float
        Height over ``contact_tol`` across which the press is faded in, m.  Default 0: a plan sample is
        pressed ``press_depth`` or not at all, a step in the command wherever the plan comes down on
        the plane or lifts off it (the letters write on the plane throughout).  A plan that touches
        and lifts again and again (one's own strokes) gets from each step an impulse of desired
        acceleration (500-1200 rad/s^2 at the shoulder on 1 kHz): with a ramp the press follows the
        plan's height by a quintic smoothstep, twice differentiable.
    """

    stiffness: float = 2000.0
    damping: float = 20.0
    friction: float = 0.2
    force_error: float = -0.2
    press_depth: float = 5e-4
    contact_tol: float = 1e-4
    contact_band: float = 5e-3
    press_ramp: float = 0.0

    def build(
        self, client: int, arm_body: int, tip_link: int, tip_radius: float, placement: Placement
    ) -> None:
        """Create the bodies in ``client``."""
        self.client, self.arm, self.tip_link, self.placement = client, arm_body, tip_link, placement
        half = (0.5, 0.5, 0.01)
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
        top = placement.translation[2] - tip_radius
        self.table = p.createMultiBody(
            0, shape, basePosition=(0.0, 0.0, top - half[2]), physicsClientId=client
        )
        p.changeDynamics(
            self.table,
            -1,
            lateralFriction=self.friction,
            contactStiffness=self.stiffness,
            contactDamping=self.damping,
            physicsClientId=client,
        )
        p.changeDynamics(arm_body, tip_link, lateralFriction=self.friction, physicsClientId=client)
        # the base plate stands on the table: not a collision
        p.setCollisionFilterPair(arm_body, self.table, -1, -1, 0, physicsClientId=client)
        self.obstacle = None

    def command(self, x_task: np.ndarray) -> np.ndarray:
        """The commanded task-frame path: samples on the plane pressed ``press_depth`` into it (faded in
        over ``press_ramp`` above it)."""
        x = np.array(x_task, dtype=float)
        if self.press_ramp <= 0:
            x[x[:, 2] <= self.contact_tol, 2] -= self.press_depth
            return x
        u = np.clip((self.contact_tol + self.press_ramp - x[:, 2]) / self.press_ramp, 0.0, 1.0)
        x[:, 2] -= self.press_depth * u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
        return x

    def contact_mask(self, x_task: np.ndarray) -> np.ndarray:
        """Samples at which the pen may touch the plane (force query needed)."""
        return np.asarray(x_task)[:, 2] <= self.contact_band

    def tip_contact_query(self) -> tuple[int, int, int, int, int]:
        """Positional arguments of ``p.getContactPoints`` for the pen tip on the table (after
        :meth:`build`); :meth:`tip_force` sums what it returns."""
        # positional client id: pybullet's keyword parsing costs more than the query's Python side
        return self.arm, self.table, self.tip_link, -1, self.client

    def tip_force(self) -> tuple[float, float, float]:
        """Force of the plane on the pen tip (world frame, N), from the last step's contacts."""
        return contact_force(p.getContactPoints(*self.tip_contact_query()))

    @property
    def estimate_gain(self) -> float:
        """``F^_e = estimate_gain * F_e``: the controller's contact-force estimate."""
        return 1.0 + self.force_error

    def collisions(self) -> int:
        """Number of contact points that are collisions (anything but the pen tip on the table)."""
        n = sum(
            1
            for c in p.getContactPoints(self.arm, self.table, physicsClientId=self.client)
            if c[3] != self.tip_link
        )
        if self.obstacle is not None:
            n += len(p.getContactPoints(self.arm, self.obstacle, physicsClientId=self.client))
        return n

    def clearance(self, max_distance: float = 0.1) -> float:
        """Minimum distance arm <-> obstacle (m); ``inf`` without an obstacle or beyond ``max_distance``."""
        if self.obstacle is None:
            return np.inf
        pts = p.getClosestPoints(self.arm, self.obstacle, max_distance, physicsClientId=self.client)
        return min((c[8] for c in pts), default=np.inf)


@dataclass
class ObstacleScene(WritingPlane):
    """The table plus the obstacle: ``n_blocks`` stacked 2 cm cubes and a 2 x 8 x 0.2 cm lip on top.

    Parameters
    ----------
    n_blocks : int
        Number of cubes (1-3). Default 1.
    press_depth : float
        Default 0: in this task the pen is set down on the start and target points, not pressed
        (pressing 0.5 mm as when writing makes the lift-off a force step of ~1 N whose transient
        dominates the first second of every run).
    (other parameters as :class:`WritingPlane`)
    """

    n_blocks: int = 1
    press_depth: float = 0.0

    def build(self, client, arm_body, tip_link, tip_radius, placement):
        super().build(client, arm_body, tip_link, tip_radius, placement)
        if not 1 <= self.n_blocks <= 3:
            raise ValueError("the obstacle has 1 to 3 blocks")
        boxes = [(tuple(b.half_extents), tuple(b.center)) for b in obstacle_boxes(self.n_blocks)]
        s = placement.scale
        shape = p.createCollisionShapeArray(
            [p.GEOM_BOX] * len(boxes),
            halfExtents=[[h * s for h in half] for half, _ in boxes],
            collisionFramePositions=[[s * v for v in c] for _, c in boxes],  # body frame; yaw below
            physicsClientId=client,
        )
        quat = p.getQuaternionFromEuler((0.0, 0.0, placement.yaw))
        self.obstacle = p.createMultiBody(
            0, shape, basePosition=placement.translation, baseOrientation=quat, physicsClientId=client
        )
        p.changeDynamics(self.obstacle, -1, lateralFriction=self.friction, physicsClientId=client)
