"""The arm's joints as pybullet numbers them, and the parallelogram's closure map.

The PHANToM drives its elbow through a parallelogram, a closed kinematic loop.  pybullet simulates
trees, so ``phantom.urdf`` models the loop as a tree with two *passive* joints (the crank and the
parallelogram's link) whose ``<mimic>`` tags state the loop's constraint: each passive angle is a
fixed multiple of the elbow angle.  With the three actuated joints ``q = (waist, shoulder, elbow)``
every movable joint of the tree then follows linearly,

.. math::

    q_{tree} = S\\, q, \\qquad \\dot q_{tree} = S\\, \\dot q,

and because ``S`` is constant the loop's dynamics are the tree's, folded (d'Alembert):
``M(q) = S^T M_{tree} S``, ``h(q, \\dot q) = S^T h_{tree}(S q, S \\dot q)``, ``G = S^T G_{tree}``.
The torques on the actuated joints are the generalised forces of ``q`` as they are (the rows of
``S`` for them are unit rows).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p

ACTUATED = ("waist", "shoulder", "elbow")
TIP = "pen_tip"


@dataclass(frozen=True)
class ArmStructure:
    """Joint and link indices of the loaded arm, and the closure map ``q_tree = S q``.

    Attributes
    ----------
    actuated : tuple of int
        pybullet joint indices of waist, shoulder, elbow.
    tree : tuple of int
        Every movable joint, in pybullet's order (the order of ``calculateMassMatrix``'s rows).
    S : ndarray (len(tree), 3)
        ``d q_tree / d q``.
    mimics : tuple of (int, int, float)
        ``(passive joint, joint it follows, multiplier)`` for each loop constraint.
    tip_link : int
        Link index of the pen tip.
    """

    actuated: tuple[int, ...]
    tree: tuple[int, ...]
    S: np.ndarray
    mimics: tuple[tuple[int, int, float], ...]
    tip_link: int

    def tree_positions(self, q: np.ndarray) -> list[float]:
        """All movable joints' angles for actuated angles ``q``."""
        return (self.S @ np.asarray(q, dtype=float)).tolist()

    def tree_velocities(self, qd: np.ndarray) -> list[float]:
        """All movable joints' velocities (or accelerations) for actuated ones."""
        return (self.S @ np.asarray(qd, dtype=float)).tolist()


def read_structure(client: int, body: int, urdf: str | Path) -> ArmStructure:
    """The :class:`ArmStructure` of ``body``, loaded from ``urdf`` in ``client``.

    Raises
    ------
    ValueError
        Naming the URDF and the joint if an actuated joint or the tip link is missing, a movable joint
        is neither actuated nor a ``<mimic>`` of an actuated joint, or a mimic has an offset (the gear
        constraints that close the loop in simulation hold relative angles at zero offset).
    """
    index: dict[str, int] = {}
    links: dict[str, int] = {}
    movable: list[int] = []
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, j, physicsClientId=client)
        index[info[1].decode()] = j
        links[info[12].decode()] = j
        if info[2] != p.JOINT_FIXED:
            movable.append(j)
    for name in ACTUATED:
        if name not in index:
            raise ValueError(f"{urdf}: no joint named {name!r} (expected the joints {ACTUATED})")
    if TIP not in links:
        raise ValueError(f"{urdf}: no link named {TIP!r} (the end effector)")
    actuated = tuple(index[n] for n in ACTUATED)

    mimic_of: dict[int, tuple[int, float]] = {}
    for joint in ET.parse(urdf).getroot().iter("joint"):
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        name, leader = joint.get("name"), mimic.get("joint")
        if leader not in ACTUATED:
            raise ValueError(f"{urdf}: joint {name!r} mimics {leader!r}, which is not one of {ACTUATED}")
        if float(mimic.get("offset", "0")) != 0.0:
            raise ValueError(f"{urdf}: joint {name!r} has a mimic offset; only zero offsets are supported")
        mimic_of[index[name]] = (index[leader], float(mimic.get("multiplier", "1")))

    S = np.zeros((len(movable), len(ACTUATED)))
    for row, j in enumerate(movable):
        if j in actuated:
            S[row, actuated.index(j)] = 1.0
        elif j in mimic_of:
            leader, multiplier = mimic_of[j]
            S[row, actuated.index(leader)] = multiplier
        else:
            name = next(n for n, i in index.items() if i == j)
            raise ValueError(
                f"{urdf}: movable joint {name!r} is neither actuated {ACTUATED} nor a <mimic> of one"
            )
    mimics = tuple((j, leader, m) for j, (leader, m) in sorted(mimic_of.items()))
    return ArmStructure(actuated, tuple(movable), S, mimics, links[TIP])
