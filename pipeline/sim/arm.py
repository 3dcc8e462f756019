"""The simulated arm (pybullet, torque control) and its rigid-body models.

Two roles, kept apart on purpose:

* :class:`Arm` is the *true* plant: the URDF loaded into the scene's DIRECT client, default velocity
  motors reduced to the URDF's joint friction so that the commanded torque is the only actuation,
  the parallelogram's loop closed by gear constraints (:mod:`pipeline.sim.structure`), stepped at
  the control rate.
* :class:`RigidBodyModel` answers ``M(q)``, ``C(q, q')`` and ``G(q)`` for a URDF in a client of its own
  (it never takes part in the physics), folded onto the three actuated joints.
  :func:`nominal_model` builds the controllers' model from a copy of the URDF whose masses, inertias
  and centres of mass are off by a relative error (20 % by default), written to a temporary file on
  the fly.

pybullet exposes ``M(q)`` (``calculateMassMatrix``) and ``C(q, q') q' + G(q)``
(``calculateInverseDynamics`` with zero acceleration), not the matrix ``C``.  The Christoffel form of
``C`` -- the one for which ``M' - 2C`` is skew-symmetric (Property 1 of the paper) -- is bilinear
and symmetric in its velocity arguments, ``C(q, u) w = B_q(u, w)`` with ``B_q(v, v) = h(q, v) =
C(q, v) v``, so polarisation recovers its columns exactly from inverse dynamics:
``C(q, u) e_k = (h(q, u + e_k) - h(q, u - e_k)) / 4``.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pybullet as p

from pipeline.sim.phantom_kinematics import URDF_PATH
from pipeline.sim.structure import ArmStructure, read_structure

GRAVITY = (0.0, 0.0, -9.81)
LOOP_MAX_TORQUE = 100.0  # N m; far above what the drives deliver, so the loop never slips
LOOP_ERP = 0.9  # fraction of the loop's drift corrected per step (0.2 leaves 4x the residual)


def load_arm_urdf(client: int, urdf: str | Path = URDF_PATH) -> tuple[int, ArmStructure]:
    """Load the arm as a fixed-base body with the URDF's own inertias; returns its id and structure.

    pybullet's default link velocity damping (0.04) is switched off: it is a numerical device, not a
    property of the arm, whose losses are the URDF's joint damping and friction.
    """
    body = p.loadURDF(
        str(urdf),
        useFixedBase=True,
        flags=p.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=client,
    )
    for link in range(-1, p.getNumJoints(body, physicsClientId=client)):
        p.changeDynamics(body, link, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
    return body, read_structure(client, body, urdf)


class Arm:
    """The true arm in a pybullet client, under joint-torque control.

    Parameters
    ----------
    client : int
        pybullet client (DIRECT) that holds the scene.
    urdf : path
        The arm's URDF.
    """

    def __init__(self, client: int, urdf: str | Path = URDF_PATH) -> None:
        self.client = client
        self.body, self.structure = load_arm_urdf(client, urdf)
        self.joints = list(self.structure.actuated)
        self.tip_link = self.structure.tip_link
        tree = self.structure.tree
        self._friction = [p.getJointInfo(self.body, j, physicsClientId=client)[7] for j in tree]
        self._set_friction()
        for passive, leader, multiplier in self.structure.mimics:
            # the gear row holds q_passive - multiplier q_leader at zero (velocity level, drift by erp)
            cid = p.createConstraint(
                self.body,
                leader,
                self.body,
                passive,
                p.JOINT_GEAR,
                [0, 1, 0],
                [0, 0, 0],
                [0, 0, 0],
                physicsClientId=client,
            )
            p.changeConstraint(
                cid, gearRatio=-multiplier, maxForce=LOOP_MAX_TORQUE, erp=LOOP_ERP, physicsClientId=client
            )

    def _set_friction(self) -> None:
        """Each joint's velocity motor, held at zero velocity with its force capped at the URDF's joint
        friction, is that joint's dry (Coulomb) friction; torque commands act on top of it
        (pybullet's default cap would hold every joint still).  pybullet turns the cap into an
        impulse with the time step in force when it is set, so :meth:`reset` sets it again."""
        tree = list(self.structure.tree)
        p.setJointMotorControlArray(
            self.body,
            tree,
            p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(tree),
            forces=self._friction,
            physicsClientId=self.client,
        )

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Put the arm at joint angles ``q`` with velocities ``qd`` (the passive joints follow)."""
        qs, vs = self.structure.tree_positions(q), self.structure.tree_velocities(qd)
        for j, qj, vj in zip(self.structure.tree, qs, vs):
            p.resetJointState(self.body, j, qj, vj, physicsClientId=self.client)
        self._set_friction()

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles and velocities, one round trip (views into one array: built once, not twice)."""
        s = p.getJointStates(self.body, self.joints, physicsClientId=self.client)
        x = np.array([s[0][0], s[1][0], s[2][0], s[0][1], s[1][1], s[2][1]])
        return x[:3], x[3:]

    def apply(self, tau: list[float] | np.ndarray) -> None:
        """Command joint torques for the next step."""
        forces = tau if isinstance(tau, list) else tau.tolist()
        p.setJointMotorControlArray(
            self.body, self.joints, p.TORQUE_CONTROL, forces=forces, physicsClientId=self.client
        )

    def tip_position(self) -> np.ndarray:
        """Pen-tip position from pybullet's own forward kinematics (for checks, not the loop)."""
        ls = p.getLinkState(
            self.body, self.tip_link, computeForwardKinematics=True, physicsClientId=self.client
        )
        return np.array(ls[4])

    def link_points(self, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """``{link name: (frame origin, centre of mass)}`` in the world frame at joint angles ``q``.

        Puts the arm at ``q`` at rest (for drawings and checks of the geometry, not for the loop).
        """
        self.reset(q, np.zeros(len(self.joints)))
        n = p.getNumJoints(self.body, physicsClientId=self.client)
        states = p.getLinkStates(
            self.body, list(range(n)), computeForwardKinematics=True, physicsClientId=self.client
        )
        names = [p.getJointInfo(self.body, j, physicsClientId=self.client)[12].decode() for j in range(n)]
        return {name: (np.array(st[4]), np.array(st[0])) for name, st in zip(names, states)}


class RigidBodyModel:
    """``M(q)``, ``C(q, q')``, ``G(q)`` of a URDF, evaluated by pybullet in a private DIRECT client.

    The loop's passive joints are folded in (:mod:`pipeline.sim.structure`): every term is of the
    three actuated joints.  Satisfies the ``DynamicsModel`` protocol of
    :mod:`idmp.control.controllers`.
    """

    def __init__(self, urdf: str | Path = URDF_PATH) -> None:
        self.client = p.connect(p.DIRECT)
        p.setGravity(*GRAVITY, physicsClientId=self.client)
        self.body, self.structure = load_arm_urdf(self.client, urdf)
        self.urdf = Path(urdf)
        self.n = len(self.structure.actuated)

    def close(self) -> None:
        """Disconnect the private client."""
        if self.client >= 0:
            p.disconnect(self.client)
            self.client = -1

    def __del__(self) -> None:  # the client is a process-wide resource
        # Not built (connect failed: no ``client``), or the client is gone already (pybullet.error).
        with contextlib.suppress(AttributeError, p.error):
            self.close()

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """``M(q) qdd + C(q, qd) qd + G(q)``, (3,)."""
        st = self.structure
        tau = p.calculateInverseDynamics(
            self.body,
            st.tree_positions(q),
            st.tree_velocities(qd),
            st.tree_velocities(qdd),
            physicsClientId=self.client,
        )
        return st.S.T @ np.array(tau)

    def _id(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return self.inverse_dynamics(q, qd, np.zeros(self.n))

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Inertia matrix ``M(q)``, (3, 3)."""
        st = self.structure
        M = np.array(p.calculateMassMatrix(self.body, st.tree_positions(q), physicsClientId=self.client))
        return st.S.T @ M @ st.S

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torque ``G(q)``, (3,)."""
        return self._id(q, np.zeros(self.n))

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Christoffel-form Coriolis/centrifugal matrix ``C(q, q')``, (3, 3), by polarisation."""
        qd = np.asarray(qd, dtype=float)
        eye = np.eye(self.n)
        cols = [self._id(q, qd + ek) - self._id(q, qd - ek) for ek in eye]
        return np.stack(cols, axis=1) / 4.0  # the G(q) parts cancel in each difference

    def terms(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``M, C, G`` along a trajectory, (T, 3), (T, 3) -> (T, 3, 3), (T, 3, 3), (T, 3).

        Called once per plan, before the control loop: the nominal terms of the controller depend on
        ``q_d, q_d'`` only.
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        qd = np.atleast_2d(np.asarray(qd, dtype=float))
        st, body, client, n = self.structure, self.body, self.client, self.n
        # The same pybullet calls as mass_matrix, coriolis_matrix and gravity, and the same bits: S has
        # one entry 0 or +-1 per row of each joint, so the tree's angles and velocities are exact in any
        # summation order, and the folds S^T (.) are checked equal to the per-sample ones
        # (tests/pipeline/sim/test_sim.py).  Batched, a plan costs its 8 pybullet calls per sample and little
        # else.
        zero = st.tree_velocities(np.zeros(n))
        eye = np.eye(n)
        shifted = np.empty((len(q), 2 * n, n))  # q' + e_k, q' - e_k for each joint k
        shifted[:, 0::2] = qd[:, None, :] + eye
        shifted[:, 1::2] = qd[:, None, :] - eye
        inverse_dynamics, mass_matrix = p.calculateInverseDynamics, p.calculateMassMatrix
        masses, taus = [], []
        for positions, velocities in zip((q @ st.S.T).tolist(), (shifted @ st.S.T).tolist()):
            masses.append(mass_matrix(body, positions, physicsClientId=client))
            tau = [inverse_dynamics(body, positions, v, zero, physicsClientId=client) for v in velocities]
            tau.append(inverse_dynamics(body, positions, zero, zero, physicsClientId=client))
            taus.append(tau)
        M = st.S.T @ np.array(masses) @ st.S
        folded = np.array(taus) @ st.S  # (T, 2n + 1, n): S^T tau of each call
        # polarisation, as coriolis_matrix: the G(q) parts cancel in each difference
        C = np.stack([folded[:, 2 * k] - folded[:, 2 * k + 1] for k in range(n)], axis=2) / 4.0
        return M, C, folded[:, 2 * n]


def perturbed_urdf(
    rel_error: float = 0.2, seed: int = 0, src: str | Path = URDF_PATH, out_dir: str | None = None
) -> Path:
    """Write a copy of the URDF with masses, inertias and centres of mass off by ``rel_error``.

    Every moving link's mass, inertia tensor (one factor for the whole tensor, so it stays physical)
    and centre of mass is multiplied by ``1 + s rel_error`` with an independent random sign
    ``s = +-1`` (seeded), so each one is wrong by exactly ``rel_error``.  Joint damping and friction
    are dropped: the nominal model does not know them either.

    Returns
    -------
    Path
        The temporary URDF (the caller may delete it; :func:`nominal_model` does).
    """
    rng = np.random.default_rng(seed)

    def _factor() -> float:
        return float(1.0 + rel_error * rng.choice([-1.0, 1.0]))

    tree = ET.parse(src)
    for link in tree.getroot().iter("link"):
        inertial = link.find("inertial")
        if link.get("name") == "base" or inertial is None:  # the fixed base moves nothing
            continue
        mass = inertial.find("mass")
        mass.set("value", repr(float(mass.get("value")) * _factor()))
        inertia = inertial.find("inertia")
        scale = _factor()
        for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
            inertia.set(key, repr(float(inertia.get(key)) * scale))
        origin = inertial.find("origin")
        if origin is not None:
            xyz = np.array([float(v) for v in origin.get("xyz").split()])
            xyz *= _factor()
            origin.set("xyz", " ".join(repr(float(v)) for v in xyz))
    for dyn in tree.getroot().iter("dynamics"):
        dyn.set("damping", "0")
        dyn.set("friction", "0")
    fd, name = tempfile.mkstemp(prefix="phantom_nominal_", suffix=".urdf", dir=out_dir)
    os.close(fd)
    tree.write(name)
    return Path(name)


def nominal_model(rel_error: float = 0.2, seed: int = 0) -> RigidBodyModel:
    """The controllers' nominal model: the arm with a ``rel_error`` relative parameter error."""
    path = perturbed_urdf(rel_error, seed)
    try:
        return RigidBodyModel(path)
    finally:
        path.unlink(missing_ok=True)  # pybullet has parsed it; nothing reads it again
