"""Forward kinematics of haptic devices, for drivers that publish joint states and no usable pose.

A :class:`DeviceModel` turns the joint angles a driver publishes (``sensor_msgs/msg/JointState``, in the
driver's order and sign conventions) into the pen position, in metres, in the frame the same driver
family publishes its pose in, so that a joints-only log and a pose log of the same motion give the same
demonstration.  :data:`DEVICES` holds the models; :func:`device` looks one up by name.

What the drivers publish (read from their sources)
--------------------------------------------------
All the ROS drivers of the Phantom Omni / Geomagic Touch wrap OpenHaptics: ``HD_CURRENT_JOINT_ANGLES``
:math:`(j_1, j_2, j_3)` (base, shoulder, and the *absolute* forearm angle, the Omni's forearm being
driven through a parallelogram), ``HD_CURRENT_GIMBAL_ANGLES`` :math:`(g_1, g_2, g_3)` and
``HD_CURRENT_POSITION`` / ``HD_CURRENT_TRANSFORM`` in millimetres, in the OpenHaptics device frame
(x to the user's right, y up, z towards the user).

* fsuarez6/phantom_omni ``omni_common/src/omni_state.cpp`` (ROS 1), and its ROS 2 ports
  MarylandRoboticsCenter/Geomagic_Touch_ROS2 and goldengeko/Geomagic_Touch_ROS2 (same file), plus
  bharatm11/Geomagic_Touch_ROS_Drivers: ``<omni_name>/joint_states`` with names ``waist, shoulder,
  elbow, yaw, pitch, roll`` and positions :math:`(-j_1,\\ j_2,\\ j_3 - j_2,\\ -g_1 + \\pi,\\
  -g_2 - 3\\pi/4,\\ -g_3 - \\pi)`; ``<omni_name>/pose`` (PoseStamped, frame ``reference_frame``,
  default ``/map``) with position :math:`(x, -z, y)_{HD} / 1000` m.  Its orientation applies a fixed
  rotation about z to the HD rotation that does not match the axis swap of the position (the ROS 2
  port flags that block as unverified); :meth:`DeviceModel.forward` does not reproduce that quaternion.
  ``<omni_name>/state`` (omni_msgs/OmniState) carries the pose in the driver's ``units`` parameter,
  millimetres by default, although the .msg comment says metres.
* WPI-AIM/ros_geomagic ``geomagic_control/src/device_node.cpp``: the same joint names and mapping
  except roll :math:`= g_3 + \\pi`; ``pose`` (PoseStamped, frame ``world``) with the HD transform's
  translation *in millimetres*, unconverted, in the HD frame.
* RViMLab/geomagic_touch_x_ros2 (Touch X, a different mechanism): raw ``joint_angle_1..3,
  gimbal_angle_1..3`` and a TF ``touch_x_base -> touch_x_ee``; not modelled here.
* The URDF shared by these packages (fsuarez6/phantom_omni ``omni_description/urdf/omni.urdf``,
  identical joints in WPI-AIM/ros_geomagic ``geomagic_description/urdf/geomagic.urdf``; BSD), whose
  joint variables are the published ones.  It approximates the geometry (links of 134 mm and
  80 + 52.5 mm, an elbow zero of 1.5 rad for :math:`\\pi/2`): it is a display model, millimetres to a
  centimetre away from the device.  Shipped, without its meshes, as ``devices/omni_description.urdf``.

Commits read: fsuarez6/phantom_omni 0c8961d, WPI-AIM/ros_geomagic 441542c (its recording: 725ab0b),
MarylandRoboticsCenter/Geomagic_Touch_ROS2 7a13541, goldengeko/Geomagic_Touch_ROS2 6580199,
bharatm11/Geomagic_Touch_ROS_Drivers 34e9fac, RViMLab/geomagic_touch_x_ros2 57da5c9,
Ubitrack/tools_python_console 3f70e3c.

The kinematics
--------------
With :math:`\\theta` the OpenHaptics angles recovered from the published joints (``joint_signs``,
``zero_offsets`` and ``elbow_relative``, see :class:`DeviceModel`), the gimbal centre and the stylus
frame are

.. math::

    p = R_{out} \\left( R_y(-\\theta_1) \\begin{pmatrix} 0 \\\\ L_1 \\sin\\theta_2 - L_2 \\cos\\theta_3
        \\\\ L_1 \\cos\\theta_2 + L_2 \\sin\\theta_3 \\end{pmatrix} + c \\right), \\qquad
    R = R_{out}\\, R_y(-\\theta_1) R_x(-\\theta_3) R_y(\\theta_4) R_x(-\\theta_5) R_z(-\\theta_6)\\, R_{tool}

with :math:`L_1 = L_2 = 133.35` mm and :math:`c = (0, 23.35, -168.35)` mm (the shoulder pivot in the HD
frame).  The position is Ubitrack's nominal Phantom model (Ubitrack/tools_python_console
``utinteractiveconsole/plugins/calibration/algorithms/phantom_forward_kinematics.py``, whose origin is
the arm's zero pose, :math:`c = (0, L_2, -L_1)`), moved to the OpenHaptics origin; the rotation is
the same file's rotation matrix, factored into the product above (a test checks the factorisation).

What has been checked, and how
------------------------------
* **Position against the device.** WPI-AIM/ros_geomagic ships a recording of a real device made with
  its Touch driver (``geomagic_control/geomagic1_2016-11-29-21-49-47.bag``; the bag does not name the
  model) with ``joint_states`` and ``HD_CURRENT_POSITION`` from the same servo frame.  Over its 2743
  samples the model reproduces the position with a median error of 2.7e-6 mm (float32 joint angles),
  99th percentile 0.09 mm, max 0.21 mm (while moving fast; presumably the publisher reading the servo
  thread's state unlocked).  Fitting the lengths gives 133.3496 and 133.3501 mm; :math:`c` is the
  fitted value, rounded.  48 samples, evenly spaced over the motion, are in
  ``tests/pipeline/robots/test_haptic_devices.py``.
* **The closed form against the URDF.** ``phantom_omni_urdf`` is the same closed form with the URDF's
  numbers.  Over random joints it equals a double-precision chain of the URDF's own joint transforms
  (in the test) to 1e-15 (gimbal centre = ``tip`` link, and the ``tip`` frame; the ``stylus`` frame to
  4e-6, the URDF writing :math:`\\pi` as 3.14159), and pybullet's FK of the shipped URDF to its
  single precision (1.4e-8 m, 5e-7); yourdfpy 0.0.60, run once outside the project, to 1e-16.  That
  checks the signs, axes and joint coupling of the code, not the device.
* **Orientation against the device: not checked.**  The recording has no transform.  The gimbal
  chain is Ubitrack's with raw gimbal angles (its default, uncalibrated correction); at rest in the
  inkwell it puts the stylus z axis (OpenHaptics: from the tip back along the pen) up and towards the
  user, as it should, which is all that is known.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DEVICES", "DeviceModel", "device", "quaternion_from_matrix"]

_PI = np.pi


@dataclass(frozen=True)
class DeviceModel:
    """A Phantom-type arm (waist, shoulder, parallelogram forearm, 3-axis gimbal), as a driver publishes it.

    The OpenHaptics angles are recovered from the published joints :math:`q` by

    .. math::

        \\theta_i = s_i\\, (q_i + [i = 3]\\, e\\, q_2) + o_i

    (:math:`s` = ``joint_signs``, :math:`o` = ``zero_offsets``, :math:`e` = ``elbow_relative``: the
    driver publishes the forearm angle relative to the upper arm, :math:`j_3 - j_2`), then
    :meth:`forward` applies the closed form of the module docstring.

    Attributes
    ----------
    name : str
        Registry key.
    joint_names : tuple of str
        The ``JointState.name`` the driver publishes, in its order (waist, shoulder, elbow, then the
        three gimbal joints).
    joint_signs, zero_offsets : tuple of float
        :math:`s_i` and :math:`o_i` (rad) above, one per joint.
    elbow_relative : bool
        The third joint is published relative to the second.
    link_lengths : tuple of float
        :math:`(L_1, L_2)`, upper arm and forearm, m.
    shoulder : tuple of float
        :math:`c`, the shoulder pivot in the OpenHaptics frame, m.
    frame : str
        The frame :meth:`forward` returns, in words.
    frame_rotation : tuple of tuple of float
        :math:`R_{out}`, OpenHaptics frame -> output frame (3x3, rows).
    tool_rotation : tuple of tuple of float
        :math:`R_{tool}`, the stylus frame's constant right factor (3x3, rows).
    joint_limits : tuple of (float, float)
        Range of the first three published joints (rad); :meth:`inverse` is exact within it.
    doc : str
        What the model is and where its numbers come from.
    aliases : tuple of str
        Other names :func:`device` accepts.
    """

    name: str
    joint_names: tuple[str, ...]
    joint_signs: tuple[float, ...]
    zero_offsets: tuple[float, ...]
    elbow_relative: bool
    link_lengths: tuple[float, float]
    shoulder: tuple[float, float, float]
    frame: str
    frame_rotation: tuple[tuple[float, float, float], ...]
    tool_rotation: tuple[tuple[float, float, float], ...]
    joint_limits: tuple[tuple[float, float], ...]
    doc: str = ""
    aliases: tuple[str, ...] = ()

    def angles(self, q: np.ndarray) -> np.ndarray:
        """The OpenHaptics angles :math:`\\theta` (N, J) of published joints ``q`` (N, J), J = 3 or 6."""
        q = self._joints(q)
        j = q.shape[1]
        q = q.copy()
        if self.elbow_relative:
            q[:, 2] += q[:, 1]
        return np.asarray(self.joint_signs[:j]) * q + np.asarray(self.zero_offsets[:j])

    def forward(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Gimbal-centre position and stylus orientation of published joint positions.

        Parameters
        ----------
        q : array_like, (N, J) or (J,)
            Joint positions (rad) in :attr:`joint_names` order; J = 6, or 3 (arm only, then no
            orientation).

        Returns
        -------
        position : ndarray, (N, 3)
            Metres, in :attr:`frame`.
        orientation : ndarray (N, 4) or None
            Unit quaternions ``x, y, z, w`` (w >= 0) of the stylus frame in :attr:`frame`; ``None``
            for J = 3.
        """
        th = self.angles(q)
        l1, l2 = self.link_lengths
        c1, s1 = np.cos(th[:, 0]), np.sin(th[:, 0])
        r = l1 * np.cos(th[:, 1]) + l2 * np.sin(th[:, 2])
        h = l1 * np.sin(th[:, 1]) - l2 * np.cos(th[:, 2])
        p_hd = np.column_stack([-r * s1, h, r * c1]) + np.asarray(self.shoulder)
        r_out = np.asarray(self.frame_rotation)
        position = p_hd @ r_out.T
        if th.shape[1] < 6:
            return position, None
        rot = (
            _rot("y", -th[:, 0])
            @ _rot("x", -th[:, 2])
            @ _rot("y", th[:, 3])
            @ _rot("x", -th[:, 4])
            @ _rot("z", -th[:, 5])
        )
        return position, quaternion_from_matrix(r_out @ rot @ np.asarray(self.tool_rotation))

    def inverse(self, position: np.ndarray) -> np.ndarray:
        """The first three published joints that put the gimbal centre at ``position``.

        The closed-form solution with the pen in front of the waist axis (:math:`L_1\\cos\\theta_2 +
        L_2\\sin\\theta_3 \\ge 0`) and the elbow below the line shoulder-pen (forearm angle relative to
        the upper arm in :math:`(-\\pi, 0)`), which is the whole joint range of the device:
        ``forward(inverse(p))`` reproduces ``p`` for any reachable ``p`` and ``inverse(forward(q))``
        reproduces ``q`` within :attr:`joint_limits` while the pen is in front of the waist axis.

        Parameters
        ----------
        position : array_like, (N, 3) or (3,)
            Metres, in :attr:`frame`.

        Returns
        -------
        ndarray, (N, 3)
            Waist, shoulder, elbow as the driver publishes them (rad).

        Raises
        ------
        ValueError
            A position out of reach of the arm (more than 1e-9 m beyond it).
        """
        p = np.atleast_2d(np.asarray(position, dtype=float))
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"position must be (N, 3), got shape {np.shape(position)}")
        l1, l2 = self.link_lengths
        d = p @ np.asarray(self.frame_rotation) - np.asarray(self.shoulder)  # R_out^T p - c, row-wise
        th1 = np.arctan2(-d[:, 0], d[:, 2])
        r = np.hypot(d[:, 0], d[:, 2])
        h = d[:, 1]
        reach2 = r**2 + h**2
        cos_psi = (reach2 - l1**2 - l2**2) / (2 * l1 * l2)
        # 1e-9 m of slack at full stretch/fold, so that forward(q) at a limit round-trips
        slack = 1e-9 * (l1 + l2) / (l1 * l2)
        bad = np.abs(cos_psi) > 1 + slack
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(
                f"{self.name}: {int(bad.sum())} position(s) out of reach, first {p[i].tolist()} m at "
                f"index {i} ({np.sqrt(reach2[i]) * 1e3:.2f} mm from the shoulder; reach "
                f"{abs(l1 - l2) * 1e3:.2f} to {(l1 + l2) * 1e3:.2f} mm)"
            )
        psi = -np.arccos(np.clip(cos_psi, -1.0, 1.0))  # forearm relative to upper arm, elbow down
        th2 = np.arctan2(h, r) - np.arctan2(l2 * np.sin(psi), l1 + l2 * np.cos(psi))
        th3 = th2 + psi + _PI / 2
        s, o = np.asarray(self.joint_signs[:3]), np.asarray(self.zero_offsets[:3])
        q = (np.column_stack([th1, th2, th3]) - o) / s
        if self.elbow_relative:
            q[:, 2] -= q[:, 1]
        return q

    def _joints(self, q: np.ndarray) -> np.ndarray:
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if q.ndim != 2 or q.shape[1] not in (3, len(self.joint_names)):
            raise ValueError(
                f"{self.name}: joint positions must be (N, 3) or (N, {len(self.joint_names)}) in the order "
                f"{', '.join(self.joint_names)}; got shape {np.shape(q)}"
            )
        return q


def _rot(axis: str, a: np.ndarray) -> np.ndarray:
    """Rotations (N, 3, 3) about a coordinate axis by angles ``a`` (N,)."""
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    rows = {
        "x": [[one, zero, zero], [zero, c, -s], [zero, s, c]],
        "y": [[c, zero, s], [zero, one, zero], [-s, zero, c]],
        "z": [[c, -s, zero], [s, c, zero], [zero, zero, one]],
    }[axis]
    return np.moveaxis(np.array(rows), -1, 0)


def quaternion_from_matrix(rot: np.ndarray) -> np.ndarray:
    """Unit quaternions ``x, y, z, w`` (N, 4), w >= 0, of rotation matrices (N, 3, 3), vectorised.

    Shepperd's method: each row uses the largest of :math:`w, x, y, z` as the pivot, so no division
    by a small number.
    """
    m = np.asarray(rot, dtype=float).reshape(-1, 3, 3)
    tr = np.trace(m, axis1=1, axis2=2)
    diag = np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    pivot = np.argmax(np.column_stack([diag, tr]), axis=1)  # 0..2: x, y, z; 3: w
    q = np.empty((len(m), 4))
    for k in range(4):
        sel = pivot == k
        if not sel.any():
            continue
        a = m[sel]
        if k == 3:
            s = 2.0 * np.sqrt(1.0 + tr[sel])
            q[sel] = np.column_stack(
                [
                    (a[:, 2, 1] - a[:, 1, 2]) / s,
                    (a[:, 0, 2] - a[:, 2, 0]) / s,
                    (a[:, 1, 0] - a[:, 0, 1]) / s,
                    s / 4,
                ]
            )
            continue
        i, j, n = k, (k + 1) % 3, (k + 2) % 3
        s = 2.0 * np.sqrt(1.0 + a[:, i, i] - a[:, j, j] - a[:, n, n])
        v = np.empty((len(a), 4))
        v[:, i] = s / 4
        v[:, j] = (a[:, j, i] + a[:, i, j]) / s
        v[:, n] = (a[:, n, i] + a[:, i, n]) / s
        v[:, 3] = (a[:, n, j] - a[:, j, n]) / s
        q[sel] = v
    q *= np.where(q[:, 3:] < 0, -1.0, 1.0)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


_IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
#: OpenHaptics (x right, y up, z to the user) -> the omni_state ``pose`` frame: (x, -z, y).
_HD_TO_OMNI_POSE = ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0))
#: OpenHaptics -> the URDF's ``base`` (x left, y to the user, z up): the transpose of URDF -> HD.
_HD_TO_URDF = ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0))
_OMNI_JOINTS = ("waist", "shoulder", "elbow", "yaw", "pitch", "roll")
_URDF_LIMITS = ((-0.98, 0.98), (0.0, 1.75), (-0.81, 1.25))  # omni.urdf, waist/shoulder/elbow
_TOUCH_ARM = {"link_lengths": (0.13335, 0.13335), "shoulder": (0.0, 0.02335, -0.16835)}

GEOMAGIC_TOUCH = DeviceModel(
    name="geomagic_touch",
    joint_names=_OMNI_JOINTS,
    joint_signs=(-1.0, 1.0, 1.0, -1.0, -1.0, -1.0),
    zero_offsets=(0.0, 0.0, 0.0, _PI, -3 * _PI / 4, -_PI),
    elbow_relative=True,
    **_TOUCH_ARM,
    frame="the omni_state driver's <omni_name>/pose frame: OpenHaptics origin, x right, y away from "
    "the user, z up; metres",
    frame_rotation=_HD_TO_OMNI_POSE,
    tool_rotation=_IDENTITY,
    joint_limits=_URDF_LIMITS,
    doc="Phantom Omni / Geomagic Touch as published by fsuarez6/phantom_omni omni_state.cpp and its "
    "ROS 2 ports (MarylandRoboticsCenter/Geomagic_Touch_ROS2, goldengeko/Geomagic_Touch_ROS2): "
    "forward(joint_states) gives what their <omni_name>/pose position says.  Lengths from the "
    "device recording of WPI-AIM/ros_geomagic (see the module docstring).",
    aliases=("phantom_omni",),
)

GEOMAGIC_TOUCH_WPI = DeviceModel(
    name="geomagic_touch_wpi",
    joint_names=_OMNI_JOINTS,
    joint_signs=(-1.0, 1.0, 1.0, -1.0, -1.0, 1.0),
    zero_offsets=(0.0, 0.0, 0.0, _PI, -3 * _PI / 4, -_PI),
    elbow_relative=True,
    **_TOUCH_ARM,
    frame="OpenHaptics device frame (x right, y up, z towards the user); metres (the driver's own "
    "pose topic has these coordinates in millimetres)",
    frame_rotation=_IDENTITY,
    tool_rotation=_IDENTITY,
    joint_limits=_URDF_LIMITS,
    doc="Geomagic Touch as published by WPI-AIM/ros_geomagic geomagic_control/src/device_node.cpp "
    "(roll = g3 + pi); the position is HD_CURRENT_POSITION / 1000, checked against that repository's "
    "recording of a real device.",
    aliases=("geomagic_control",),
)

PHANTOM_OMNI_URDF = DeviceModel(
    name="phantom_omni_urdf",
    joint_names=_OMNI_JOINTS,
    joint_signs=(-1.0, 1.0, 1.0, -1.0, 1.0, 1.0),
    zero_offsets=(0.0, 0.0, _PI / 2 - 1.5, 0.0, 0.5 - _PI / 2, 0.0),
    elbow_relative=True,
    link_lengths=(0.134, 0.08 + 0.0525),
    shoulder=(0.0, 0.09 + 0.035, 0.0),
    frame="the URDF's base link (x left, y towards the user, z up); metres",
    frame_rotation=_HD_TO_URDF,
    # R_y(pi) R_URDF->HD: the roll joint's rpy (pi, pi, 0) and the frame change on the right
    tool_rotation=((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0)),
    joint_limits=_URDF_LIMITS,
    doc="The omni_description URDF (fsuarez6/phantom_omni omni_description/urdf/omni.urdf, BSD): the "
    "position of its 'tip' link (the gimbal centre) and the orientation of its 'stylus' link, i.e. what "
    "robot_state_publisher and rviz show for the driver's joint_states.  A display model, mm to cm "
    "away from the device; use geomagic_touch for data.",
)

#: Device models by name and alias.
DEVICES: dict[str, DeviceModel] = {
    key: model
    for model in (GEOMAGIC_TOUCH, GEOMAGIC_TOUCH_WPI, PHANTOM_OMNI_URDF)
    for key in (model.name, *model.aliases)
}


def device(name: str) -> DeviceModel:
    """The model called ``name`` (or one of its aliases).

    Raises
    ------
    ValueError
        Unknown name; the message lists the known ones.
    """
    try:
        return DEVICES[name]
    except KeyError:
        raise ValueError(
            f"unknown haptic device model {name!r}; known: {', '.join(sorted(DEVICES))}"
        ) from None
