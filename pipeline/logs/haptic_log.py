"""The data model of a haptic demonstration log, independent of how the file encodes it.

:class:`Topics` names the topics of one device, :class:`HapticLog` holds the samples of one log in
SI units; both the reader (:mod:`pipeline.logs.reader`) and the writer (:mod:`pipeline.logs.writer`)
speak only these types, so the stages never see MCAP records.  The ROS 2 type names live here too
because the reader, the writer and the CDR codec all refer to them.

Time base
---------
Two clocks meet in a log: each message's ``header.stamp`` (the driver's clock, which may be the
device's own and far from the host's) and the recorder's *log time* (the host's receive time, the one
clock every topic shares).

* ``HapticLog.t`` -- the sample times, seconds since ``time_origin_ns``: header stamps by default
  (``stamp="header"``; log time for a message without a header), or log time (``stamp="log"``).
* ``HapticLog.log_t`` -- the same samples' log times, seconds since ``log_origin_ns``; ``None`` when
  they are the sample times themselves (the logs :func:`pipeline.logs.writer.write_log` writes).
* ``button_t`` is on the log clock, so that segmentation compares the button with ``log_t`` and a
  driver's clock offset can never mis-cut a demonstration; ``clock_offset_s`` reports that offset.

Pose samples are kept in file order, **not** sorted, so that a clock going backwards stays visible
to the ``align`` stage, which decides.  Force and joint positions are resampled onto the samples by
linear interpolation on the log clock (held constant beyond their first/last sample).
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
        Absolute time (ns) of ``t = 0``; the earliest sample time.  (An addition to the agreed
        interface, with a default, so the stamps survive a round trip to the nanosecond.)
    orientation : ndarray (N, 4) or None
        The pen's orientation as a unit quaternion ``(x, y, z, w)`` where the message has one.
        Learning is position-only; the orientation is carried for the recording.
    log_t : ndarray (N,) or None
        Log time of each sample, seconds since ``log_origin_ns``; ``None``: equal to ``t``.
    log_origin_ns : int or None
        Absolute log time (ns) of ``log_t = 0``; ``None``: ``time_origin_ns``.
    clock_offset_s : float
        Median of (header stamp - log time) over the pose samples, seconds; 0 without stamps.
    broken : str or None
        Why the file could be read only in part (a salvaged truncation); ``None`` for a whole file.
    pose_source : str
        Where the positions come from (the pose topic and type, or the forward kinematics used).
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
    orientation: np.ndarray | None = None
    log_t: np.ndarray | None = None
    log_origin_ns: int | None = None
    clock_offset_s: float = 0.0
    broken: str | None = None
    pose_source: str = ""

    @property
    def segment_t(self) -> np.ndarray:
        """The samples' times on the log clock, the one the button is on."""
        return self.t if self.log_t is None else self.log_t


def stamp_dict(ns: int) -> dict[str, int]:
    """Absolute nanoseconds as a ``builtin_interfaces/Time`` dict.

    Both encodings store stamps this way (the CDR header and the JSON sample's ``stamp``), so the
    split lives with the time base rather than in either codec.
    """
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nsec}
