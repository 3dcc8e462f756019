"""The ROS 2 CDR codec: message definitions, a fast PoseStamped path, and the checked generic codec.

rosbag2 stores ``cdr`` messages with ``ros2msg`` schemas.  Generic decoding and encoding go
through mcap-ros2-support (:class:`mcap_ros2.decoder.DecoderFactory`, and the ``serialize_dynamic``
encoder its writer uses), wrapped so that every failure is a :class:`DataError` naming the file,
topic and time.  PoseStamped is the hot path (1 kHz for minutes), so it has a vectorised
fixed-layout encode/decode, :func:`encode_pose_cdr` and :func:`decode_pose_cdr`, which a test holds
to mcap-ros2-support's bytes and decoded values bit for bit; the other header-plus-float64s types
(:data:`STAMPED_F64_COUNTS`) share the decoder (:func:`decode_stamped_f64_cdr`), and a driver's
JointState, whose names never change, has one too (:func:`decode_joint_state_cdr`).

:data:`MSGDEFS` holds the schema text of every type :func:`pipeline.logs.writer.write_log` writes,
in rosbag2's concatenated form.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from mcap.records import Message
from mcap_ros2._dynamic import serialize_dynamic  # the encoder mcap_ros2.writer.Writer uses
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory

from pipeline.logs.haptic_log import BOOL, JOINT_STATE, POSE_STAMPED, WRENCH_STAMPED
from pipeline.logs.scan import TopicMessages
from pipeline.runtime.errors import DataError

__all__ = [
    "MSGDEFS",
    "STAMPED_F64_COUNTS",
    "decode_joint_state_cdr",
    "decode_pose_cdr",
    "decode_pose_stamped_cdr",
    "decode_stamped_f64_cdr",
    "encode_pose_cdr",
    "ros2_decoder",
    "ros2_encoder",
]


# --------------------------------------------------------------------------------------------
# Message definitions (ros2msg concatenated form, as rosbag2 stores them)
# --------------------------------------------------------------------------------------------

_SEP = "\n" + "=" * 80 + "\n"
_DEFS = {
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
    "geometry_msgs/Pose": "Point position\nQuaternion orientation",
    "geometry_msgs/Wrench": "Vector3 force\nVector3 torque",
}


def _msgdef(main: str, deps: Sequence[str]) -> str:
    """``main`` followed by the definitions it depends on, each under a ``MSG:`` separator."""
    return main + "".join(f"{_SEP}MSG: {d}\n{_DEFS[d]}" for d in deps) + "\n"


#: ros2msg schema text for every type :func:`pipeline.logs.writer.write_log` writes.
MSGDEFS: dict[str, str] = {
    POSE_STAMPED: _msgdef(
        "std_msgs/Header header\nPose pose",
        ["geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion", "std_msgs/Header"],
    ),
    WRENCH_STAMPED: _msgdef(
        "std_msgs/Header header\nWrench wrench",
        ["geometry_msgs/Wrench", "geometry_msgs/Vector3", "std_msgs/Header"],
    ),
    JOINT_STATE: _msgdef(
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort",
        ["std_msgs/Header"],
    ),
    BOOL: "bool data\n",
}


# --------------------------------------------------------------------------------------------
# Fixed-layout CDR for stamped messages (the hot paths: 1 kHz x minutes of samples)
# --------------------------------------------------------------------------------------------

#: Stamped types that are a header followed by nothing but float64s, and how many.
STAMPED_F64_COUNTS: dict[str, int] = {
    POSE_STAMPED: 7,  # position xyz, orientation xyzw
    "geometry_msgs/msg/PoseWithCovarianceStamped": 43,  # pose (7), covariance (36)
    WRENCH_STAMPED: 6,  # force xyz, torque xyz
    "geometry_msgs/msg/PointStamped": 3,
    "geometry_msgs/msg/Vector3Stamped": 3,
}


def _pose_layout(frame_id: bytes) -> tuple[int, int]:
    """(offset of the 7 float64s, total length) of a little-endian PoseStamped CDR message.

    Layout: 4-byte encapsulation header, int32 sec, uint32 nanosec, uint32 string length (with
    NUL), the string, padding so that the float64s are 8-aligned *relative to the end of the
    encapsulation header*, then position xyz and orientation xyzw.
    """
    n = len(frame_id) + 1
    body = 12 + n
    body += (-body) % 8
    return 4 + body, 4 + body + 56


def encode_pose_cdr(
    stamp_ns: np.ndarray, position: np.ndarray, frame_id: str = "", orientation: np.ndarray | None = None
) -> list[bytes]:
    """PoseStamped messages as little-endian CDR, vectorised.

    ``orientation`` (N, 4) is ``x, y, z, w``; identity when omitted.  Produces the bytes
    mcap-ros2-support's encoder produces (a test checks it).
    """
    fid = frame_id.encode()
    off, total = _pose_layout(fid)
    n = len(stamp_ns)
    buf = np.zeros((n, total), np.uint8)
    buf[:, 1] = 1  # CDR_LE
    stamp_ns = np.asarray(stamp_ns, np.int64)
    sec, nsec = np.divmod(stamp_ns, 1_000_000_000)
    buf[:, 4:8] = sec.astype("<i4").view(np.uint8).reshape(n, 4)
    buf[:, 8:12] = nsec.astype("<u4").view(np.uint8).reshape(n, 4)
    buf[:, 12:16] = np.frombuffer(struct.pack("<I", len(fid) + 1), np.uint8)
    if fid:
        buf[:, 16 : 16 + len(fid)] = np.frombuffer(fid, np.uint8)
    floats = np.zeros((n, 7), "<f8")
    floats[:, :3] = position
    if orientation is None:
        floats[:, 6] = 1.0
    else:
        floats[:, 3:] = orientation
    buf[:, off:] = floats.view(np.uint8).reshape(n, 56)
    raw = buf.tobytes()
    return [raw[i * total : (i + 1) * total] for i in range(n)]


def decode_stamped_f64_cdr(datas: Sequence[bytes], count: int) -> tuple[np.ndarray, np.ndarray] | None:
    """``(stamp_ns (N,), values (N, count))`` of CDR messages laid out as a Header then ``count`` float64s.

    The types of :data:`STAMPED_F64_COUNTS`, without Python loops.  Returns ``None`` when the
    payloads do not all share one little-endian layout of that shape (then the caller uses the
    generic decoder): a frame_id that changes length, big-endian CDR, another type.
    """
    if not datas:
        return np.zeros(0, np.int64), np.zeros((0, count))
    total = len(datas[0])
    if total < 16 + 8 * count or any(len(d) != total for d in datas):
        return None
    arr = np.frombuffer(b"".join(datas), np.uint8).reshape(len(datas), total)
    if np.any(arr[:, 0] != 0) or np.any(arr[:, 1] != 1):
        return None
    strlen = np.ascontiguousarray(arr[:, 12:16]).view("<u4")[:, 0]
    body = 12 + strlen.astype(np.int64)
    body += (-body) % 8
    if np.any(4 + body + 8 * count != total):
        return None
    sec = np.ascontiguousarray(arr[:, 4:8]).view("<i4")[:, 0].astype(np.int64)
    nsec = np.ascontiguousarray(arr[:, 8:12]).view("<u4")[:, 0].astype(np.int64)
    values = np.ascontiguousarray(arr[:, total - 8 * count :]).view("<f8").astype(float)
    return sec * 1_000_000_000 + nsec, values


def decode_pose_stamped_cdr(datas: Sequence[bytes]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """PoseStamped CDR payloads -> ``(stamp_ns (N,), position (N, 3), orientation (N, 4) xyzw)``.

    Vectorised; ``None`` when the layout does not allow it (see :func:`decode_stamped_f64_cdr`).
    """
    out = decode_stamped_f64_cdr(datas, 7)
    if out is None:
        return None
    stamp, v = out
    return stamp, v[:, :3].copy(), v[:, 3:].copy()


def decode_pose_cdr(datas: Sequence[bytes]) -> tuple[np.ndarray, np.ndarray] | None:
    """Decode PoseStamped CDR payloads to ``(stamp_ns (N,), position (N, 3))`` without Python loops.

    Returns ``None`` when the payloads do not all share one little-endian layout (then the caller
    uses the generic decoder).
    """
    out = decode_pose_stamped_cdr(datas)
    return None if out is None else (out[0], out[1])


def decode_joint_state_cdr(datas: Sequence[bytes]) -> tuple[np.ndarray, tuple[str, ...], np.ndarray] | None:
    """JointState CDR payloads -> ``(stamp_ns (N,), names, position (N, J))``, vectorised.

    A driver publishes the same frame_id and joint names in every message, so everything before the
    positions is the same bytes in all of them; that is checked (bytes 12 up to the first position
    equal in every payload, equal lengths), and then the positions are a strided view.  Returns
    ``None`` otherwise, or when a message has no positions, for the generic decoder to deal with.
    """
    if not datas:
        return None
    first = datas[0]
    total = len(first)
    try:
        off = 12  # past encapsulation (4) and stamp (8); CDR aligns relative to byte 4
        (n,) = struct.unpack_from("<I", first, off)
        off += 4 + n  # frame_id
        off += -(off - 4) % 4
        (count,) = struct.unpack_from("<I", first, off)
        off += 4
        names = []
        for _ in range(count):
            off += -(off - 4) % 4
            (n,) = struct.unpack_from("<I", first, off)
            names.append(first[off + 4 : off + 3 + n].decode())
            off += 4 + n
        off += -(off - 4) % 4
        (joints,) = struct.unpack_from("<I", first, off)
        off += 4
        off += -(off - 4) % 8
    except (struct.error, UnicodeDecodeError):
        return None
    start, end = off, off + 8 * joints
    if joints == 0 or joints != count or end > total or first[:2] != b"\x00\x01":
        return None
    if any(len(d) != total for d in datas):
        return None
    arr = np.frombuffer(b"".join(datas), np.uint8).reshape(len(datas), total)
    if np.any(arr[:, 12:start] != arr[0, 12:start]) or np.any(arr[:, :2] != arr[0, :2]):
        return None
    sec = np.ascontiguousarray(arr[:, 4:8]).view("<i4")[:, 0].astype(np.int64)
    nsec = np.ascontiguousarray(arr[:, 8:12]).view("<u4")[:, 0].astype(np.int64)
    position = np.ascontiguousarray(arr[:, start:end]).view("<f8").astype(float)
    return sec * 1_000_000_000 + nsec, tuple(names), position


# --------------------------------------------------------------------------------------------
# Generic codec (mcap-ros2-support), failures as located DataErrors
# --------------------------------------------------------------------------------------------


def ros2_decoder(path: str, tm: TopicMessages) -> Callable[..., Any]:
    """A decoder ``decode(data, message=None)`` for the cdr messages of ``tm``.

    Checks the encodings and parses the schema up front, so that a foreign or damaged file fails
    once, naming the topic, rather than deep inside mcap-ros2-support; ``message`` only serves to
    name the log time in a decode error.

    Raises
    ------
    DataError
        Message encoding not ``cdr``, schema encoding not ``ros2msg``, an unparsable schema; and,
        from the decoder, a message that does not decode.
    """
    if tm.message_encoding != "cdr":
        raise DataError(
            f"{path}: topic {tm.topic}: unknown message encoding {tm.message_encoding!r} "
            f"(schema {tm.schema_name!r}); expected 'cdr' (ROS 2) or 'json'"
        )
    if tm.schema is None or tm.schema_encoding != "ros2msg":
        raise DataError(
            f"{path}: topic {tm.topic}: unknown schema encoding {tm.schema_encoding!r} for cdr messages; "
            "expected 'ros2msg'"
        )
    try:
        dec = Ros2DecoderFactory().decoder_for("cdr", tm.schema)
    except Exception as exc:  # noqa: BLE001
        raise DataError(
            f"{path}: topic {tm.topic}: cannot parse ros2msg schema {tm.schema_name!r}: {exc}"
        ) from None
    assert dec is not None

    def decode(data: bytes, m: Message | None = None) -> Any:
        try:
            return dec(data)
        except Exception as exc:  # noqa: BLE001
            when = f" at log_time {m.log_time * 1e-9:.6f} s" if m is not None else ""
            raise DataError(
                f"{path}: topic {tm.topic}: cannot decode {tm.schema_name} message{when}: {exc}"
            ) from None

    return decode


def ros2_encoder(type_name: str) -> Callable[[Any], bytes]:
    """The CDR encoder of one of the :data:`MSGDEFS` types (a dict message -> bytes).

    mcap-ros2-support's own, so that what we write is what rosbag2 tools expect.
    """
    return serialize_dynamic(type_name, MSGDEFS[type_name])[type_name]
