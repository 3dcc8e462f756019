"""The message shapes real haptic drivers publish, read from a :class:`~pipeline.logs.stream.TopicStream`.

Drivers disagree on how to publish a pose: ``geometry_msgs/msg/PoseStamped`` (the Phantom drivers'
``pose``), a TF (``tf2_msgs/msg/TFMessage``, one transform per child frame), a ``TransformStamped``,
a ``PointStamped``, a pose inside a state message of their own, or only joint states (then
:mod:`pipeline.robots.haptic_devices` computes it).  Buttons come as ``std_msgs/msg/Bool``, ``int32
grey_button`` (``omni_msgs/msg/OmniButtonEvent``), or an element of the ``int32[] buttons`` of a
``sensor_msgs/msg/Joy`` or a state message.  :func:`pose_samples`, :func:`button_samples`,
:func:`joint_samples` and :func:`wrench_samples` turn each into arrays.

Fields are dotted paths with optional indices (``state.pose``, ``buttons[0]``; :func:`parse_field`).
Messages are whatever ``stream.decode`` returns (mcap-ros2-support's dynamic objects, rosbags'
dataclasses, ``SimpleNamespace`` for JSON), read by attribute only.  A sample's stamp is the
message's own ``header.stamp``; without one, that of the nearest object along the field path that
has a ``header`` (``state.header`` for ``state.pose``, the chosen ``TransformStamped``'s for a TF);
without any, ``stamp`` is ``None`` and the caller times the samples by their log time.

Hot CDR topics (a pose or joint state at 1 kHz for minutes) take the vectorised decoders of
:mod:`pipeline.logs.cdr` when their layout allows, else the generic path; a test holds both to the
same bits.  Every failure is a :class:`DataError` naming the file, topic, type, and for a field the
fields the message has.
"""

from __future__ import annotations

import contextlib
import dataclasses
import numbers
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from pipeline.logs.cdr import STAMPED_F64_COUNTS, decode_joint_state_cdr, decode_stamped_f64_cdr
from pipeline.logs.stream import TopicStream
from pipeline.runtime.errors import DataError

__all__ = [
    "JOINT_STATE",
    "POSE_FIELDS",
    "TF_MESSAGE",
    "WRENCH_FIELDS",
    "ButtonSamples",
    "JointSamples",
    "PoseSamples",
    "WrenchSamples",
    "button_samples",
    "joint_samples",
    "parse_field",
    "pose_samples",
    "stamp_ns",
    "wrench_samples",
]

TF_MESSAGE = "tf2_msgs/msg/TFMessage"
JOINT_STATE = "sensor_msgs/msg/JointState"
#: Where the pose is in the types :func:`pose_samples` reads without a ``pose_field``.
POSE_FIELDS: dict[str, str] = {
    "geometry_msgs/msg/PoseStamped": "pose",
    "geometry_msgs/msg/PoseWithCovarianceStamped": "pose.pose",
    "geometry_msgs/msg/TransformStamped": "transform",
    "geometry_msgs/msg/PointStamped": "point",
    "geometry_msgs/msg/Vector3Stamped": "vector",
    "nav_msgs/msg/Odometry": "pose.pose",
}
#: Where the wrench is in the types :func:`wrench_samples` reads.
WRENCH_FIELDS: dict[str, str] = {"geometry_msgs/msg/WrenchStamped": "wrench", "geometry_msgs/msg/Wrench": ""}
_STEP = re.compile(r"([A-Za-z_]\w*)((?:\[\d+\])*)")

Steps = tuple[tuple[str, tuple[int, ...]], ...]


@dataclass
class PoseSamples:
    """One sample per message (per selected transform, for a TF).

    Attributes
    ----------
    log_time : ndarray of int64, (N,)
        Receive time of the message, ns.
    stamp : ndarray of int64 (N,) or None
        Header stamp, ns; ``None`` when the message has no header (see the module docstring).
    position : ndarray, (N, 3)
        As published (metres for every standard type).
    orientation : ndarray (N, 4) or None
        Quaternion ``x, y, z, w`` as published; ``None`` for a Point or Vector3.
    frame : str or None
        The TF child frame read; ``None`` for other types.
    skipped : int
        TF messages without that frame (a /tf topic interleaves all frames).
    """

    log_time: np.ndarray
    stamp: np.ndarray | None
    position: np.ndarray
    orientation: np.ndarray | None
    frame: str | None = None
    skipped: int = 0


@dataclass
class ButtonSamples:
    """One state per message: ``log_time``, ``stamp`` (or ``None``) as in :class:`PoseSamples`, and
    ``pressed`` (bool, (N,)): the button field is non-zero."""

    log_time: np.ndarray
    stamp: np.ndarray | None
    pressed: np.ndarray


@dataclass
class JointSamples:
    """``log_time``, ``stamp`` as in :class:`PoseSamples`; ``names`` of the joints (fixed for the log)
    and their ``position`` (N, J) in that order, rad (or m for prismatic joints)."""

    log_time: np.ndarray
    stamp: np.ndarray | None
    names: tuple[str, ...]
    position: np.ndarray


@dataclass
class WrenchSamples:
    """``log_time``, ``stamp`` as in :class:`PoseSamples`; ``force`` (N, 3) N and ``torque`` (N, 3) N m."""

    log_time: np.ndarray
    stamp: np.ndarray | None
    force: np.ndarray
    torque: np.ndarray


def parse_field(field: str) -> Steps:
    """``"a.b[1].c"`` -> ``(("a", ()), ("b", (1,)), ("c", ()))``; ``""`` is the message itself.

    Raises
    ------
    ValueError
        Not a dotted path of identifiers, each with optional non-negative ``[i]`` indices.
    """
    if field == "":
        return ()
    steps = []
    for part in field.split("."):
        m = _STEP.fullmatch(part.strip())
        if m is None:
            raise ValueError(
                f"field {field!r}: {part!r} is not a field name with optional [index]es; "
                "expected e.g. 'data', 'buttons[0]', 'state.pose', 'transforms[1].transform'"
            )
        steps.append((m.group(1), tuple(int(i) for i in re.findall(r"\d+", m.group(2)))))
    return tuple(steps)


def _fields(obj: Any) -> str:
    """The field names of a decoded message, whichever decoder made it (rosbags, mcap, JSON)."""
    if dataclasses.is_dataclass(obj):
        names = [f.name for f in dataclasses.fields(obj)]
    else:  # mcap-ros2-support's dynamic classes have slots, SimpleNamespace a __dict__
        names = list(getattr(type(obj), "__slots__", ()) or getattr(obj, "__dict__", {}))
    return ", ".join(n for n in names if not n.startswith("_")) or "none"


def _has(obj: Any, *names: str) -> bool:
    return all(hasattr(obj, n) for n in names)


def _spell(steps: Steps) -> str:
    return ".".join(name + "".join(f"[{i}]" for i in idx) for name, idx in steps) or "(the message)"


class _Where:
    """What an error names: file, topic, type and the message's log time."""

    def __init__(self, path: str, stream: TopicStream):
        self.path, self.stream = path, stream

    def __call__(self, i: int | None = None) -> str:
        s = self.stream
        at = f" at log_time {s.log_time[i] * 1e-9:.6f} s" if i is not None and i < len(s.log_time) else ""
        return f"{self.path}: topic {s.topic}: {s.msgtype} message{at}"


def _walk(msg: Any, steps: Steps, where: Callable[[], str]) -> tuple[Any, Any]:
    """``(target, header)``: the object at ``steps`` and the header that stamps it (or ``None``).

    The header is the message's own, else that of the nearest object on the path that has one.
    """
    obj, header, nearest = msg, getattr(msg, "header", None), None
    for k, (name, idx) in enumerate(steps):
        if k and hasattr(obj, "header"):
            nearest = obj.header
        if not hasattr(obj, name):
            # an array has no fields to list: say what it is instead ("fields: none" misleads)
            array = _array_text(obj)
            has = f"is {array}, not a message" if array else f"has fields: {_fields(obj)}"
            parent = "it" if k == 0 else _spell(steps[:k])
            raise DataError(f"{where()} has no field {_spell(steps[: k + 1])!r}; {parent} {has}")
        obj = getattr(obj, name)
        for j, i in enumerate(idx):
            n = _len(obj)
            if n is None or i >= n:
                what = f"an array of {n}" if n is not None else f"a {type(obj).__name__}"
                raise DataError(
                    f"{where()}: field {_spell(steps[:k] + ((name, idx[:j]),))!r} is {what}; "
                    f"index [{i}] is out of range (field {_spell(steps)!r})"
                )
            obj = obj[i]
    return obj, header if header is not None else nearest


def _array_text(obj: Any) -> str | None:
    """``"an array of 7 numbers"`` (or ``"... 3 messages"``) for an array field; ``None`` for anything
    else.  Said in errors where a field's fields would be listed: an array has none."""
    n = _len(obj)
    if n is None:
        return None
    if n == 0:
        return "an empty array"
    if isinstance(obj, np.ndarray):  # rosbags decodes a numeric array to one
        numeric = obj.dtype.kind in "biufc"
    else:  # mcap-ros2-support and the JSON codec to a list; bytes are numbers too
        numeric = isinstance(obj, (bytes, bytearray)) or all(isinstance(v, numbers.Number) for v in obj)
    return f"an array of {n} {'numbers' if numeric else 'messages'}"


def _len(obj: Any) -> int | None:
    """The length of an array field (list, tuple, ndarray, bytes); ``None`` for anything else."""
    if isinstance(obj, str) or not hasattr(obj, "__getitem__"):
        return None
    try:
        return len(obj)
    except TypeError:  # numpy scalars have __getitem__ but no length
        return None


def stamp_ns(header: Any) -> int:
    """A header's stamp in ns: ROS 2 and rosbags' ROS 1 (``sec``/``nanosec``), or ``secs``/``nsecs``."""
    st = header.stamp
    sec = st.sec if hasattr(st, "sec") else st.secs
    ns = st.nanosec if hasattr(st, "nanosec") else getattr(st, "nsec", None) or getattr(st, "nsecs", 0)
    return int(sec) * 1_000_000_000 + int(ns)


def _stamps(headers: list[Any]) -> np.ndarray | None:
    if not headers or headers[0] is None:
        return None
    return np.fromiter((stamp_ns(h) for h in headers), np.int64, len(headers))


def _unknown_type(where: _Where, role: str, expected: list[str], hint: str = "") -> DataError:
    s = where.stream
    fields = ""
    if len(s):
        # A message that does not decode: the type is the news, not the fields.
        with contextlib.suppress(DataError):
            fields = f"; its fields: {_fields(s.decode(s.raw[0]))}"
    return DataError(
        f"{where.path}: topic {s.topic}: unknown schema {s.msgtype!r}; expected {', '.join(expected)} "
        f"on the {role} topic{hint}{fields}"
    )


def pose_samples(
    stream: TopicStream,
    *,
    path: str,
    pose_field: str | None = None,
    frame: str | None = None,
    fast: bool = True,
) -> PoseSamples:
    """The positions (and orientations) a pose topic carries.

    Parameters
    ----------
    stream : TopicStream
        The pose topic.
    path : str
        The recording, for error messages.
    pose_field : str, optional
        Dotted path (with ``[i]`` indices) to a Pose (``position`` + ``orientation``), a Transform
        (``translation`` + ``rotation``), a PoseWithCovariance, or a Point/Vector3 (``x, y, z``) in
        the message (``""``: the message itself); any type.  Without it the type must be one of
        :data:`POSE_FIELDS` or :data:`TF_MESSAGE`.
    frame : str, optional
        TFMessage only: the ``child_frame_id`` to read (a leading ``/`` is ignored).  Needed when the
        topic has several child frames.
    fast : bool
        Use the vectorised CDR decoder for PoseStamped / PoseWithCovarianceStamped / PointStamped /
        Vector3Stamped when the layout allows (same values, bit for bit); ``False`` decodes every
        message.

    Returns
    -------
    PoseSamples

    Raises
    ------
    DataError
        A type without a known pose and no ``pose_field``; a field missing or of another shape; a
        TF topic with several child frames and no ``frame``, without ``frame``, or without transforms;
        ``frame`` given for a topic that is not a TF.
    """
    where = _Where(path, stream)
    tf = stream.msgtype == TF_MESSAGE and pose_field is None
    if frame is not None and not tf:
        why = "pose_field names the transform" if pose_field else f"the topic carries {stream.msgtype}"
        raise DataError(
            f"{path}: topic {stream.topic}: frame {frame!r} given, but {why}; frame selects the child "
            f"frame of a {TF_MESSAGE} topic read without pose_field (leave it unset)"
        )
    if tf:
        return _tf_samples(stream, where, frame)
    if pose_field is None:
        if stream.msgtype not in POSE_FIELDS:
            hint = (
                f", or {TF_MESSAGE}; or set data.pose_field to the path of a Pose, Point, Vector3 or "
                "Transform in the message (e.g. 'state.pose')"
            )
            raise _unknown_type(where, "pose", list(POSE_FIELDS), hint)
        pose_field = POSE_FIELDS[stream.msgtype]
    steps = parse_field(pose_field)
    count = STAMPED_F64_COUNTS.get(stream.msgtype)
    if fast and stream.encoding == "cdr" and count and pose_field == POSE_FIELDS.get(stream.msgtype):
        out = decode_stamped_f64_cdr(stream.raw, count)
        if out is not None:
            stamp, v = out
            has_q = count >= 7  # a Pose, not a Point or Vector3
            return PoseSamples(
                np.asarray(stream.log_time, np.int64), stamp, v[:, :3], v[:, 3:7] if has_q else None
            )
    msgs = stream.messages()
    targets, headers = [], []
    for i, m in enumerate(msgs):
        target, header = _walk(m, steps, lambda i=i: where(i))
        targets.append(target)
        headers.append(header)
    position, orientation = _pose_arrays(targets, where, pose_field)
    return PoseSamples(np.asarray(stream.log_time, np.int64), _stamps(headers), position, orientation)


def _pose_arrays(targets: list[Any], where: _Where, field: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Positions (N, 3) and orientations (N, 4) or None of Pose / Transform / Point objects."""
    if not targets:
        return np.zeros((0, 3)), None
    t0 = targets[0]
    if _has(t0, "pose", "covariance"):  # a PoseWithCovariance: its pose
        targets = [t.pose for t in targets]
        t0 = targets[0]
    if _has(t0, "position", "orientation"):
        p_name, q_name = "position", "orientation"
    elif _has(t0, "translation", "rotation"):
        p_name, q_name = "translation", "rotation"
    elif _has(t0, "x", "y", "z"):
        p_name, q_name = "", ""
    elif (array := _array_text(t0)) is not None:
        pick = f" (name one element, e.g. '{field}[0]')" if array.endswith("messages") else ""
        raise DataError(
            f"{where(0)}: field {field!r} is {array}, not a Pose, Transform, Point or Vector3; expected a "
            f"path to a message with fields position+orientation, translation+rotation or x, y, z{pick}"
        )
    else:
        raise DataError(
            f"{where(0)}: field {field or '(the message)'!r} is not a Pose, Transform, Point or Vector3 "
            f"(expected fields position+orientation, translation+rotation or x, y, z); it has fields: "
            f"{_fields(t0)}"
        )
    try:
        pts = [getattr(t, p_name) for t in targets] if p_name else targets
        position = np.array([(p.x, p.y, p.z) for p in pts], dtype=float)
        if not q_name:
            return position, None
        orientation = np.array([(q.x, q.y, q.z, q.w) for q in (getattr(t, q_name) for t in targets)], float)
    except (AttributeError, TypeError, ValueError) as exc:
        raise DataError(f"{where()}: field {field!r} changes shape within the topic ({exc})") from None
    return position, orientation


def _tf_samples(stream: TopicStream, where: _Where, frame: str | None) -> PoseSamples:
    """The transform of one child frame from each TF message that has it."""
    msgs = stream.messages()
    pairs: dict[str, str] = {}  # child -> parent, for the error messages
    per_msg = []
    for m in msgs:
        per_msg.append(list(m.transforms))
        for tr in per_msg[-1]:
            pairs.setdefault(str(tr.child_frame_id).lstrip("/"), str(tr.header.frame_id))
    listed = ", ".join(f"{parent} -> {child}" for child, parent in sorted(pairs.items())) or "none"
    if not pairs:
        raise DataError(f"{where()}: no transforms in {len(msgs)} messages; nothing to read a pose from")
    if frame is None:
        if len(pairs) > 1:
            raise DataError(
                f"{where()}: {len(pairs)} child frames ({listed}); set data.frame to the one to read"
            )
        frame = next(iter(pairs))
    want = frame.lstrip("/")
    if want not in pairs:
        raise DataError(f"{where()}: no transform to child frame {frame!r}; the topic has {listed}")
    keep, chosen = [], []
    for i, trs in enumerate(per_msg):
        tr = next((t for t in trs if str(t.child_frame_id).lstrip("/") == want), None)
        if tr is not None:  # the first, should a message repeat the frame
            keep.append(i)
            chosen.append(tr)
    position, orientation = _pose_arrays([t.transform for t in chosen], where, "transforms[].transform")
    return PoseSamples(
        np.asarray(stream.log_time, np.int64)[keep],
        _stamps([t.header for t in chosen]),
        position,
        orientation,
        frame=want,
        skipped=len(msgs) - len(keep),
    )


def button_samples(stream: TopicStream, button_field: str, *, path: str) -> ButtonSamples:
    """The button state each message of a button topic gives: ``button_field`` is non-zero.

    Parameters
    ----------
    stream : TopicStream
        The button topic, any type.
    button_field : str
        Dotted path with optional indices to a bool or integer: ``data`` (``std_msgs/msg/Bool``),
        ``grey_button`` (``omni_msgs/msg/OmniButtonEvent``), ``buttons[0]`` (``sensor_msgs/msg/Joy``,
        a state message's ``int32[]``), ``data[1]`` (``std_msgs/msg/Int8MultiArray``).
    path : str
        The recording, for error messages.

    Raises
    ------
    DataError
        The field missing (naming the fields the message has), an index out of range, a value that
        is not a bool or an integer (an array without an index, a float, a string).
    """
    where = _Where(path, stream)
    steps = parse_field(button_field)
    pressed = np.empty(len(stream), bool)
    headers = []
    for i, m in enumerate(stream.messages()):
        try:
            v, header = _walk(m, steps, lambda i=i: where(i))
        except DataError as exc:  # name the key too: the fields listed are what it can be set to
            raise DataError(f"{exc} (set data.button_field)") from None
        if not isinstance(v, (bool, np.bool_, numbers.Integral)):
            n = _len(v)
            what = (
                f"an array of {n}; name one element, e.g. '{button_field}[0]'" if n is not None else repr(v)
            )
            raise DataError(
                f"{where(i)}: button field {button_field!r} is {what} ({type(v).__name__}); "
                "expected a bool or an integer (set data.button_field)"
            )
        pressed[i] = v != 0
        headers.append(header)
    return ButtonSamples(np.asarray(stream.log_time, np.int64), _stamps(headers), pressed)


def joint_samples(stream: TopicStream, *, path: str, fast: bool = True) -> JointSamples:
    """Joint names and positions of a ``sensor_msgs/msg/JointState`` topic.

    Another type with ``name`` and ``position`` arrays is read the same way.  ``fast``: the
    vectorised CDR decoder when every message has the same names (the driver's case).

    Raises
    ------
    DataError
        Another type; joint names that change within the log (the columns would mean different
        joints); a message whose positions do not match its names.
    """
    where = _Where(path, stream)
    if fast and stream.encoding == "cdr" and stream.msgtype == JOINT_STATE:
        out = decode_joint_state_cdr(stream.raw)
        if out is not None:
            return JointSamples(np.asarray(stream.log_time, np.int64), out[0], out[1], out[2])
    msgs = stream.messages()
    if stream.msgtype != JOINT_STATE and msgs and not _has(msgs[0], "name", "position"):
        raise _unknown_type(where, "joints", [f"{JOINT_STATE} (fields name, position)"])
    names: tuple[str, ...] = ()
    rows, headers = [], []
    for i, m in enumerate(msgs):
        names_i = tuple(str(n) for n in m.name)
        q = np.asarray(m.position, dtype=float)
        if i == 0:
            names = names_i
        elif names_i != names:
            raise DataError(f"{where(i)}: joint names change ({names_i} after {names}); expected a fixed set")
        if q.shape != (len(names),):
            raise DataError(f"{where(i)}: {q.size} positions for {len(names)} joint names {names}")
        rows.append(q)
        headers.append(getattr(m, "header", None))
    position = np.array(rows, float).reshape(len(rows), len(names))
    return JointSamples(np.asarray(stream.log_time, np.int64), _stamps(headers), names, position)


def wrench_samples(stream: TopicStream, *, path: str, fast: bool = True) -> WrenchSamples:
    """Force and torque of a ``geometry_msgs/msg/WrenchStamped`` (or ``Wrench``) topic.

    Raises
    ------
    DataError
        Another type.
    """
    where = _Where(path, stream)
    if stream.msgtype not in WRENCH_FIELDS:
        raise _unknown_type(where, "wrench", list(WRENCH_FIELDS))
    if fast and stream.encoding == "cdr" and stream.msgtype in STAMPED_F64_COUNTS:
        out = decode_stamped_f64_cdr(stream.raw, STAMPED_F64_COUNTS[stream.msgtype])
        if out is not None:
            return WrenchSamples(np.asarray(stream.log_time, np.int64), out[0], out[1][:, :3], out[1][:, 3:])
    steps = parse_field(WRENCH_FIELDS[stream.msgtype])
    forces, torques, headers = [], [], []
    for i, m in enumerate(stream.messages()):
        w, header = _walk(m, steps, lambda i=i: where(i))
        forces.append((w.force.x, w.force.y, w.force.z))
        torques.append((w.torque.x, w.torque.y, w.torque.z))
        headers.append(header)
    force, torque = (np.array(v, float).reshape(len(v), 3) for v in (forces, torques))
    return WrenchSamples(np.asarray(stream.log_time, np.int64), _stamps(headers), force, torque)
