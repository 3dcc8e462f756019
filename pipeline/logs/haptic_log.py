"""The data model of a haptic demonstration log, independent of how the file encodes it.

:class:`Topics` names the topics of one device, :class:`HapticLog` holds the samples of one log in
SI units; both the reader (:mod:`pipeline.logs.reader`) and the writer (:mod:`pipeline.logs.writer`)
speak only these types, so the stages never see MCAP records.  The ROS 2 type names live here too
because the reader, the writer and the CDR codec all refer to them.

Time base
---------
``HapticLog.t`` is ``(header.stamp - time_origin_ns) * 1e-9`` for every message that has a header
(PoseStamped, WrenchStamped, JointState, the JSON sample's ``stamp``) and ``(log_time -
time_origin_ns) * 1e-9`` for messages that do not (``std_msgs/msg/Bool`` button events).
``time_origin_ns`` is the earliest pose stamp, kept on the log so that writing it back reproduces
the stamps to the nanosecond.  Pose samples are kept in log-time order, **not** sorted by stamp,
so that a device clock going backwards stays visible to the ``align`` stage, which decides.
Force and joint positions are resampled onto ``t`` by linear interpolation (held constant beyond
their first/last sample).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "BOOL",
    "JOINT_STATE",
    "POSE_NAMES",
    "POSE_STAMPED",
    "WRENCH_STAMPED",
    "HapticLog",
    "Topics",
    "stamp_dict",
]

POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
WRENCH_STAMPED = "geometry_msgs/msg/WrenchStamped"
JOINT_STATE = "sensor_msgs/msg/JointState"
BOOL = "std_msgs/msg/Bool"
#: Schema names accepted for the pose topic: ROS 2 spells it with ``/msg/``, some ROS 1 bridges without.
POSE_NAMES = frozenset({POSE_STAMPED, "geometry_msgs/PoseStamped"})


@dataclass(frozen=True)
class Topics:
    """Topic names of one haptic device (defaults: the Phantom/Geomagic Touch driver)."""

    pose: str = "/phantom/pose"
    button: str | None = "/phantom/button"
    wrench: str | None = None
    joints: str | None = None


@dataclass
class HapticLog:
    """The samples of one log, in SI units.

    Attributes
    ----------
    path : str
        The file read (or to be written).
    t : ndarray, (N,)
        Pose sample times in seconds since ``time_origin_ns`` (header stamps; see the module doc).
    position : ndarray, (N, 3)
        Pen-tip position in metres.
    force : ndarray (N, 3) or None
        Force in newtons, linearly interpolated onto ``t``.
    joints : ndarray (N, J) or None
        Joint positions (rad), linearly interpolated onto ``t``; ``joint_names`` names the columns.
    button_t, button_pressed : ndarray, (B,)
        Button events: time (s, same origin) and the new state.
    topics_found : dict
        Every topic in the file -> its schema name.
    time_origin_ns : int
        Absolute time (ns) of ``t = 0``; the earliest pose stamp.  (An addition to the agreed
        interface, with a default, so the stamps survive a round trip to the nanosecond.)
    """

    path: str
    t: np.ndarray
    position: np.ndarray
    force: np.ndarray | None
    joints: np.ndarray | None
    joint_names: tuple[str, ...]
    button_t: np.ndarray
    button_pressed: np.ndarray
    topics_found: dict[str, str] = field(default_factory=dict)
    time_origin_ns: int = 0


def stamp_dict(ns: int) -> dict[str, int]:
    """Absolute nanoseconds as a ``builtin_interfaces/Time`` dict.

    Both encodings store stamps this way (the CDR header and the JSON sample's ``stamp``), so the
    split lives with the time base rather than in either codec.
    """
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nsec}
