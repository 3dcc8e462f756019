"""Read a haptic demonstration log (ROS 2 bag or JSON MCAP) into a :class:`HapticLog`.

Two encodings are understood:

* **ROS 2 bags** (rosbag2's MCAP storage): ``ros2msg`` schemas, ``cdr`` messages.  The pose topic
  carries ``geometry_msgs/msg/PoseStamped`` (metres); the button topic ``std_msgs/msg/Bool`` or any
  message with a boolean/integer field named by ``button_field`` (e.g. ``omni_msgs/OmniButtonEvent``
  ``grey_button``); optionally ``geometry_msgs/msg/WrenchStamped`` and ``sensor_msgs/msg/JointState``.
  Decoded by :mod:`pipeline.logs.cdr` (PoseStamped through its fast path when the layout allows).
* **JSON MCAP**: one :data:`~pipeline.logs.json_codec.HAPTIC_SAMPLE_SCHEMA` message per sample on
  the pose topic, decoded by :mod:`pipeline.logs.json_codec`.

:func:`read_log` is the pipeline of the package: :mod:`pipeline.logs.scan` reads the file (CRCs,
salvage), then each topic is decoded and put on the time base described in
:mod:`pipeline.logs.haptic_log`.  This module only assembles; each step is a function of its own.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.errors import DataError
from pipeline.logs.cdr import decode_pose_cdr, header_stamp_ns, ros2_decoder
from pipeline.logs.haptic_log import POSE_NAMES, POSE_STAMPED, HapticLog, Topics
from pipeline.logs.json_codec import HAPTIC_SAMPLE_SCHEMA_NAME, button_events, decode_samples
from pipeline.logs.scan import Scan, TopicMessages, scan_file, topic_messages, topics_found

__all__ = ["read_log"]


@dataclass
class _PoseTopic:
    """The decoded pose topic; a JSON one also carries the force and button state of each sample."""

    stamps: np.ndarray
    position: np.ndarray
    force: np.ndarray | None = None
    buttons: list[dict] | None = None


def read_log(
    path: str | Path,
    topics: Topics = Topics(),
    *,
    button_field: str = "data",
    on_truncated: str = "salvage",
    required: tuple[str, ...] = ("pose",),
    pose_decoder: str = "fast",
) -> HapticLog:
    """Read a demonstration log (ROS 2 CDR or JSON MCAP).

    Parameters
    ----------
    path : str or Path
        The ``.mcap`` file.
    topics : Topics
        Topic names (from ``conf/data/*.yaml``).
    button_field : str
        Boolean (or integer) field of the button message giving "pressed"; ``data`` for
        ``std_msgs/msg/Bool``, ``grey_button`` for ``omni_msgs/OmniButtonEvent``.  For JSON logs,
        the key of the sample's ``buttons`` object.
    on_truncated : {"salvage", "refuse"}
        A truncated or unfinished file (no footer): keep the messages before the break and warn
        how many were kept, or raise :class:`DataError`.
    required : tuple of str
        Names of :class:`Topics` fields that must be present (``"pose"`` always is).
    pose_decoder : {"fast", "generic"}
        ``fast`` uses the vectorised PoseStamped path when the layout allows (it falls back on its
        own); ``generic`` decodes every message with mcap-ros2-support.

    Returns
    -------
    HapticLog

    Raises
    ------
    DataError
        Empty, not MCAP, truncated/unfinished (with ``on_truncated="refuse"``), corrupted (CRC),
        a required topic missing (the message lists the topics present), an unknown schema or
        encoding, a message that does not decode, a stuck JSON field.
    """
    path = str(path)
    scan = scan_file(path, on_truncated, stacklevel=2)  # the salvage warning names our caller
    found = topics_found(scan)
    _check_required(path, scan, topics, required, found)
    pose_tm = topic_messages(scan, topics.pose)
    assert pose_tm is not None
    pose = _decode_pose(path, pose_tm, pose_decoder)
    origin = int(pose.stamps.min())
    t = (pose.stamps - origin) * 1e-9

    if pose.buttons is not None:  # JSON: button events are the changes of a sample field
        button_t, button_pressed = button_events(pose.buttons, button_field, t)
    else:
        button_t, button_pressed = _ros2_button_events(path, scan, topics.button, button_field, origin)
    force = pose.force
    if force is None:
        force = _wrench_force(path, scan, topics.wrench, origin, t)
    joints, joint_names = _joint_positions(path, scan, topics.joints, origin, t)
    return HapticLog(
        path=path,
        t=t,
        position=pose.position,
        force=force,
        joints=joints,
        joint_names=joint_names,
        button_t=button_t,
        button_pressed=button_pressed,
        topics_found=found,
        time_origin_ns=origin,
    )


def _check_required(
    path: str, scan: Scan, topics: Topics, required: tuple[str, ...], found: dict[str, str]
) -> None:
    """Refuse a file that lacks the pose topic or a ``required`` one, listing what it has."""
    names = {"pose": topics.pose, "button": topics.button, "wrench": topics.wrench, "joints": topics.joints}
    for key in ("pose",) + tuple(k for k in required if k != "pose"):
        if key not in names:
            raise ValueError(f"required names a Topics field; got {key!r}, expected one of {sorted(names)}")
        topic = names[key]
        tm = topic_messages(scan, topic) if topic else None
        if tm is None or not tm.messages:
            have = ", ".join(f"{k} [{v}]" for k, v in found.items()) or "none"
            raise DataError(
                f"{path}: {key} topic {topic!r} not found (or has no messages); topics in the file: {have}"
            )


def _decode_pose(path: str, tm: TopicMessages, pose_decoder: str) -> _PoseTopic:
    """Stamps and positions of the pose topic; for JSON also its force and buttons.

    A CDR topic leaves ``force`` and ``buttons`` ``None``: those come from their own topics.
    """
    if tm.message_encoding == "json":
        s = decode_samples(path, tm)
        return _PoseTopic(s.stamps, s.position, s.force, s.buttons)
    if tm.message_encoding == "cdr" and tm.schema_name not in POSE_NAMES:
        raise DataError(
            f"{path}: topic {tm.topic}: unknown schema {tm.schema_name!r}; expected {POSE_STAMPED} (cdr) "
            f"or {HAPTIC_SAMPLE_SCHEMA_NAME} (json)"
        )
    dec = ros2_decoder(path, tm)  # also validates encodings
    if pose_decoder == "fast":
        fast = decode_pose_cdr([m.data for m in tm.messages])
        if fast is not None:
            return _PoseTopic(fast[0], fast[1])
    elif pose_decoder != "generic":
        raise ValueError(f"pose_decoder must be 'fast' or 'generic', got {pose_decoder!r}")
    n = len(tm.messages)
    stamps = np.empty(n, np.int64)
    pos = np.empty((n, 3))
    for i, m in enumerate(tm.messages):
        msg = dec(m.data, m)
        stamps[i] = header_stamp_ns(msg)
        p = msg.pose.position
        pos[i] = (p.x, p.y, p.z)
    return _PoseTopic(stamps, pos)


def _ros2_button_events(
    path: str, scan: Scan, topic: str | None, button_field: str, origin: int
) -> tuple[np.ndarray, np.ndarray]:
    """``(button_t, button_pressed)`` from a button topic, sorted by time; empty without one.

    The time is the header stamp when the message has a header, else its log time.
    """
    if not topic or (tm := topic_messages(scan, topic)) is None:
        return np.zeros(0), np.zeros(0, bool)
    dec = ros2_decoder(path, tm)
    bt, bp = [], []
    for m in tm.messages:
        msg = dec(m.data, m)
        if not hasattr(msg, button_field):
            raise DataError(
                f"{path}: topic {topic}: message {tm.schema_name} at log_time {m.log_time * 1e-9:.6f} s "
                f"has no field {button_field!r}; expected a boolean field (set button_field)"
            )
        bt.append(header_stamp_ns(msg) if hasattr(msg, "header") else m.log_time)
        bp.append(bool(getattr(msg, button_field)))
    order = np.argsort(np.asarray(bt, np.int64), kind="stable")
    return (np.asarray(bt, np.int64)[order] - origin) * 1e-9, np.asarray(bp, bool)[order]


def _wrench_force(path: str, scan: Scan, topic: str | None, origin: int, t: np.ndarray) -> np.ndarray | None:
    """Force (N, 3) of a WrenchStamped topic resampled onto ``t``; ``None`` without one."""
    if not topic or (tm := topic_messages(scan, topic)) is None or not tm.messages:
        return None
    dec = ros2_decoder(path, tm)
    ws, wf = [], []
    for m in tm.messages:
        msg = dec(m.data, m)
        ws.append(header_stamp_ns(msg))
        f = msg.wrench.force
        wf.append((f.x, f.y, f.z))
    return _resample((np.asarray(ws, np.int64) - origin) * 1e-9, np.asarray(wf, float), t)


def _joint_positions(
    path: str, scan: Scan, topic: str | None, origin: int, t: np.ndarray
) -> tuple[np.ndarray | None, tuple[str, ...]]:
    """``(joints (N, J) resampled onto t, joint names)`` of a JointState topic; ``(None, ())`` without.

    Raises :class:`DataError` when the joint names change: the columns would mean different joints.
    """
    if not topic or (tm := topic_messages(scan, topic)) is None or not tm.messages:
        return None, ()
    dec = ros2_decoder(path, tm)
    joint_names: tuple[str, ...] = ()
    js, jq = [], []
    for m in tm.messages:
        msg = dec(m.data, m)
        names_m = tuple(msg.name)
        if not joint_names:
            joint_names = names_m
        elif names_m != joint_names:
            raise DataError(
                f"{path}: topic {topic}: joint names change at stamp {header_stamp_ns(msg) * 1e-9:.9f} s "
                f"({names_m} after {joint_names}); expected a fixed set"
            )
        js.append(header_stamp_ns(msg))
        jq.append(list(msg.position))
    return _resample((np.asarray(js, np.int64) - origin) * 1e-9, np.asarray(jq, float), t), joint_names


def _resample(t_src: np.ndarray, v: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Each column of ``v`` (sampled at ``t_src``) linearly interpolated onto ``t``, held at the ends."""
    order = np.argsort(t_src, kind="stable")
    ts, vs = t_src[order], v[order]
    return np.column_stack([np.interp(t, ts, vs[:, j]) for j in range(vs.shape[1])])
