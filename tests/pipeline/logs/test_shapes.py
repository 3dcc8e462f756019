"""The message shapes of real haptic drivers (pipeline.logs.shapes): one session published as every pose
type gives the same samples; the vectorised CDR paths equal the generic decode bit for bit; buttons,
joints and wrenches; the errors name the topic, the type and the fields."""

from __future__ import annotations

import json
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from mcap.records import Schema
from mcap_ros2._dynamic import serialize_dynamic
from mcap_ros2.decoder import DecoderFactory
from numpy.testing import assert_array_equal
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from scipy.spatial.transform import Rotation

from pipeline.logs import cdr
from pipeline.logs.cdr import MSGDEFS, decode_joint_state_cdr, decode_stamped_f64_cdr, encode_pose_cdr
from pipeline.logs.haptic_log import POSE_STAMPED
from pipeline.logs.shapes import button_samples, joint_samples, parse_field, pose_samples, wrench_samples
from pipeline.logs.stream import TopicStream
from pipeline.runtime.errors import DataError

T0 = 1_700_000_000_000_000_000
N = 2000  # 2 s at 1 kHz
FILE = "session.mcap"

TOUCH_STATE = """\
std_msgs/Header header
geometry_msgs/Pose pose
geometry_msgs/Twist twist
int32[] buttons
"""
WRAPPED = "float64 t\nlab_msgs/TouchState state\n"
BUTTON_EVENT = "int32 grey_button\nint32 white_button\n"


def _store(kind: Stores = Stores.ROS2_HUMBLE):
    store = get_typestore(kind)
    store.register(get_types_from_msg(TOUCH_STATE, "lab_msgs/msg/TouchState"))
    store.register(get_types_from_msg(WRAPPED, "lab_msgs/msg/Wrapped"))
    store.register(get_types_from_msg(BUTTON_EVENT, "omni_msgs/msg/OmniButtonEvent"))
    return store


STORE = _store()
ROS1 = _store(Stores.ROS1_NOETIC)


def _session() -> SimpleNamespace:
    """Stamps on the driver's clock, log times 3 ms (plus jitter) later, a smooth pen motion."""
    rng = np.random.default_rng(0)
    t = np.arange(N) * 1e-3
    position = np.column_stack(
        [
            0.05 * np.sin(np.pi * t),
            0.03 * np.cos(np.pi * t) - 0.03,
            0.1 + 0.02 * t + 1e-5 * rng.normal(size=N),
        ]
    )
    quat = Rotation.from_rotvec(np.column_stack([0.3 * np.sin(t), 0.2 * t, -0.1 * np.cos(2 * t)])).as_quat()
    stamp = T0 + np.arange(N, dtype=np.int64) * 1_000_000
    log_time = stamp + 3_000_000 + rng.integers(0, 200_000, N)
    return SimpleNamespace(position=position, quat=quat, stamp=stamp, log_time=log_time)


S = _session()


# -- building messages with a rosbags typestore ------------------------------------------------


def _m(store, type_name: str, /, **kw: Any) -> Any:
    return store.types[type_name](**kw)


def _header(store, ns: int, frame: str = "base") -> Any:
    stamp = _m(store, "builtin_interfaces/msg/Time", sec=int(ns // 10**9), nanosec=int(ns % 10**9))
    if "seq" in store.types["std_msgs/msg/Header"].__dataclass_fields__:  # ROS 1
        return _m(store, "std_msgs/msg/Header", seq=0, stamp=stamp, frame_id=frame)
    return _m(store, "std_msgs/msg/Header", stamp=stamp, frame_id=frame)


def _xyz(store, name: str, v) -> Any:
    return _m(store, name, x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _quat(store, q) -> Any:
    return _m(store, "geometry_msgs/msg/Quaternion", x=q[0], y=q[1], z=q[2], w=q[3])


def _pose(store, p, q) -> Any:
    return _m(
        store,
        "geometry_msgs/msg/Pose",
        position=_xyz(store, "geometry_msgs/msg/Point", p),
        orientation=_quat(store, q),
    )


def _tf(store, ns: int, child: str, p, q) -> Any:
    tr = _m(
        store,
        "geometry_msgs/msg/Transform",
        translation=_xyz(store, "geometry_msgs/msg/Vector3", p),
        rotation=_quat(store, q),
    )
    return _m(
        store,
        "geometry_msgs/msg/TransformStamped",
        header=_header(store, ns),
        child_frame_id=child,
        transform=tr,
    )


def _touch_state(store, ns: int, p, q, buttons=(0, 0)) -> Any:
    zero = _xyz(store, "geometry_msgs/msg/Vector3", (0, 0, 0))
    return _m(
        store,
        "lab_msgs/msg/TouchState",
        header=_header(store, ns),
        pose=_pose(store, p, q),
        twist=_m(store, "geometry_msgs/msg/Twist", linear=zero, angular=zero),
        buttons=np.array(buttons, np.int32),
    )


def _stream(msgtype: str, msgs: list, log_time, store=STORE, topic: str = "/phantom/pose") -> TopicStream:
    """CDR (or ROS 1) bytes from the typestore, decoded back by it into rosbags dataclasses."""
    ros1 = store is ROS1
    ser = store.serialize_ros1 if ros1 else store.serialize_cdr
    de = store.deserialize_ros1 if ros1 else store.deserialize_cdr
    raw = [bytes(ser(m, msgtype)) for m in msgs]
    return TopicStream(
        topic,
        msgtype,
        "ros1" if ros1 else "cdr",
        np.asarray(log_time, np.int64),
        raw,
        lambda b: de(b, msgtype),
    )


def _mcap_decoded(stream: TopicStream, definition: str) -> TopicStream:
    """The same bytes decoded by mcap-ros2-support (its dynamic objects) instead of rosbags."""
    dec = DecoderFactory().decoder_for(
        "cdr", Schema(id=1, name=stream.msgtype, encoding="ros2msg", data=definition.encode())
    )
    return TopicStream(stream.topic, stream.msgtype, "cdr", stream.log_time, stream.raw, dec)


def _json_stream(msgtype: str, dicts: list[dict], log_time) -> TopicStream:
    raw = [json.dumps(d).encode() for d in dicts]
    return TopicStream(
        "/phantom/pose",
        msgtype,
        "json",
        np.asarray(log_time, np.int64),
        raw,
        lambda b: json.loads(b, object_hook=lambda d: SimpleNamespace(**d)),
    )


# -- one session, every shape ---------------------------------------------------------------------


def _pose_stamped(store=STORE) -> list:
    return [
        _m(store, "geometry_msgs/msg/PoseStamped", header=_header(store, s), pose=_pose(store, p, q))
        for s, p, q in zip(S.stamp, S.position, S.quat)
    ]


def _case(name: str) -> tuple[TopicStream, dict, bool, int]:
    """(stream, pose_samples kwargs, has orientation, TF messages skipped) for one way of publishing."""
    st, lt, P, Q = S.stamp, S.log_time, S.position, S.quat
    g = "geometry_msgs/msg/"
    if name == "PoseStamped":
        return _stream(g + "PoseStamped", _pose_stamped(), lt), {}, True, 0
    if name == "PoseStamped-generic":
        return _stream(g + "PoseStamped", _pose_stamped(), lt), {"fast": False}, True, 0
    if name == "PoseStamped-mcap":
        return (
            _mcap_decoded(_stream(g + "PoseStamped", _pose_stamped(), lt), MSGDEFS[POSE_STAMPED]),
            {"fast": False},
            True,
            0,
        )
    if name == "PoseStamped-ros1":
        return _stream(g + "PoseStamped", _pose_stamped(ROS1), lt, store=ROS1), {}, True, 0
    if name == "PoseStamped-json":
        dicts = [
            {
                "header": {"stamp": {"sec": int(s // 10**9), "nanosec": int(s % 10**9)}, "frame_id": "base"},
                "pose": {
                    "position": dict(zip("xyz", p.tolist())),
                    "orientation": dict(zip("xyzw", q.tolist())),
                },
            }
            for s, p, q in zip(st, P, Q)
        ]
        return _json_stream(g + "PoseStamped", dicts, lt), {}, True, 0
    if name == "PoseWithCovarianceStamped":
        msgs = [
            _m(
                STORE,
                g + "PoseWithCovarianceStamped",
                header=_header(STORE, s),
                pose=_m(STORE, g + "PoseWithCovariance", pose=_pose(STORE, p, q), covariance=np.arange(36.0)),
            )
            for s, p, q in zip(st, P, Q)
        ]
        return _stream(g + "PoseWithCovarianceStamped", msgs, lt), {}, True, 0
    if name == "Odometry":
        zero = _xyz(STORE, g + "Vector3", (0, 0, 0))
        twist = _m(
            STORE,
            g + "TwistWithCovariance",
            twist=_m(STORE, g + "Twist", linear=zero, angular=zero),
            covariance=np.zeros(36),
        )
        msgs = [
            _m(
                STORE,
                "nav_msgs/msg/Odometry",
                header=_header(STORE, s),
                child_frame_id="stylus",
                pose=_m(STORE, g + "PoseWithCovariance", pose=_pose(STORE, p, q), covariance=np.zeros(36)),
                twist=twist,
            )
            for s, p, q in zip(st, P, Q)
        ]
        return _stream("nav_msgs/msg/Odometry", msgs, lt), {}, True, 0
    if name == "TransformStamped":
        return (
            _stream(g + "TransformStamped", [_tf(STORE, s, "stylus", p, q) for s, p, q in zip(st, P, Q)], lt),
            {},
            True,
            0,
        )
    if name in ("TFMessage", "TFMessage-path"):
        # two frames in every message; "TFMessage" also has, every 10th sample, one of the other frame only
        other = (0.0, 0.0, 0.09)
        msgs, times = [], []
        for i, (s, p, q) in enumerate(zip(st, P, Q)):
            msgs.append(
                _m(
                    STORE,
                    "tf2_msgs/msg/TFMessage",
                    transforms=[_tf(STORE, s, "torso", other, Q[0]), _tf(STORE, s, "stylus", p, q)],
                )
            )
            times.append(lt[i])
            if name == "TFMessage" and i % 10 == 0:
                msgs.append(
                    _m(
                        STORE,
                        "tf2_msgs/msg/TFMessage",
                        transforms=[_tf(STORE, s + 500_000, "torso", other, Q[0])],
                    )
                )
                times.append(lt[i] + 500_000)
        kw = {"frame": "/stylus"} if name == "TFMessage" else {"pose_field": "transforms[1].transform"}
        return (
            _stream("tf2_msgs/msg/TFMessage", msgs, times, topic="/tf"),
            kw,
            True,
            (N // 10 if name == "TFMessage" else 0),
        )
    if name in ("PointStamped", "Vector3Stamped"):
        field, inner = ("point", "Point") if name == "PointStamped" else ("vector", "Vector3")
        msgs = [
            _m(STORE, g + name, header=_header(STORE, s), **{field: _xyz(STORE, g + inner, p)})
            for s, p in zip(st, P)
        ]
        return _stream(g + name, msgs, lt), {}, False, 0
    if name == "TouchState":
        msgs = [_touch_state(STORE, s, p, q) for s, p, q in zip(st, P, Q)]
        return (
            _stream("lab_msgs/msg/TouchState", msgs, lt, topic="/phantom/state"),
            {"pose_field": "pose"},
            True,
            0,
        )
    if name == "Wrapped":  # no header at the top: the stamp is state.header's
        msgs = [
            _m(STORE, "lab_msgs/msg/Wrapped", t=0.5, state=_touch_state(STORE, s, p, q))
            for s, p, q in zip(st, P, Q)
        ]
        return _stream("lab_msgs/msg/Wrapped", msgs, lt), {"pose_field": "state.pose"}, True, 0
    raise AssertionError(name)


CASES = [
    "PoseStamped",
    "PoseStamped-generic",
    "PoseStamped-mcap",
    "PoseStamped-ros1",
    "PoseStamped-json",
    "PoseWithCovarianceStamped",
    "Odometry",
    "TransformStamped",
    "TFMessage",
    "TFMessage-path",
    "PointStamped",
    "Vector3Stamped",
    "TouchState",
    "Wrapped",
]


@pytest.mark.parametrize("name", CASES)
def test_every_shape_gives_the_session_back(name):
    stream, kw, has_orientation, skipped = _case(name)
    got = pose_samples(stream, path=FILE, **kw)
    assert_array_equal(got.position, S.position)
    assert_array_equal(got.stamp, S.stamp)
    assert_array_equal(got.log_time, S.log_time)
    if has_orientation:
        assert_array_equal(got.orientation, S.quat)
    else:
        assert got.orientation is None
    assert got.skipped == skipped
    assert got.frame == ("stylus" if name == "TFMessage" else None)


def _bits(a: np.ndarray | None) -> np.ndarray | None:
    return None if a is None else np.ascontiguousarray(a, np.float64).view(np.uint64)


SPECIAL = np.array([-0.0, 5e-324, -1.7976931348623157e308, np.inf, np.nan, 1 / 3])


@pytest.mark.parametrize("frame_id", ["", "a", "abc", "abcd", "phantom_base", "x" * 13])
@pytest.mark.parametrize(
    "msgtype", ["PoseStamped", "PoseWithCovarianceStamped", "PointStamped", "Vector3Stamped"]
)
def test_fast_pose_path_is_the_generic_decode_bit_for_bit(msgtype, frame_id):
    g = "geometry_msgs/msg/"
    rng = np.random.default_rng(len(frame_id))
    p = rng.normal(size=(60, 3))
    q = rng.normal(size=(60, 4))
    p.flat[: len(SPECIAL)] = SPECIAL
    q.flat[-len(SPECIAL) :] = SPECIAL
    st = T0 + np.sort(rng.integers(0, 10**12, 60))
    if msgtype in ("PointStamped", "Vector3Stamped"):
        field, inner = ("point", "Point") if msgtype == "PointStamped" else ("vector", "Vector3")
        msgs = [
            _m(STORE, g + msgtype, header=_header(STORE, s, frame_id), **{field: _xyz(STORE, g + inner, a)})
            for s, a in zip(st, p)
        ]
    elif msgtype == "PoseStamped":
        msgs = [
            _m(STORE, g + msgtype, header=_header(STORE, s, frame_id), pose=_pose(STORE, a, b))
            for s, a, b in zip(st, p, q)
        ]
    else:
        msgs = [
            _m(
                STORE,
                g + msgtype,
                header=_header(STORE, s, frame_id),
                pose=_m(
                    STORE, g + "PoseWithCovariance", pose=_pose(STORE, a, b), covariance=rng.normal(size=36)
                ),
            )
            for s, a, b in zip(st, p, q)
        ]
    stream = _stream(g + msgtype, msgs, st)
    assert (
        decode_stamped_f64_cdr(stream.raw, cdr.STAMPED_F64_COUNTS[g + msgtype]) is not None
    )  # fast path taken
    fast, generic = pose_samples(stream, path=FILE), pose_samples(stream, path=FILE, fast=False)
    assert_array_equal(fast.stamp, generic.stamp)
    assert_array_equal(_bits(fast.position), _bits(generic.position))
    assert_array_equal(_bits(fast.orientation), _bits(generic.orientation))
    if msgtype == "PoseStamped":  # and against mcap-ros2-support's decoder
        other = pose_samples(_mcap_decoded(stream, MSGDEFS[POSE_STAMPED]), path=FILE, fast=False)
        assert_array_equal(_bits(fast.position), _bits(other.position))
        assert_array_equal(_bits(fast.orientation), _bits(other.orientation))


def test_fast_pose_path_falls_back_when_the_layout_changes():
    msgs = _pose_stamped()[:50]
    msgs[10] = _m(
        STORE, POSE_STAMPED, header=_header(STORE, int(S.stamp[10]), "a_longer_frame_id"), pose=msgs[10].pose
    )
    stream = _stream(POSE_STAMPED, msgs, S.log_time[:50])
    assert decode_stamped_f64_cdr(stream.raw, 7) is None
    got = pose_samples(stream, path=FILE)
    assert_array_equal(got.position, S.position[:50])
    assert_array_equal(got.orientation, S.quat[:50])


def test_encode_pose_cdr_with_orientation_is_mcap_ros2s_encoding():
    enc = serialize_dynamic(POSE_STAMPED, MSGDEFS[POSE_STAMPED])[POSE_STAMPED]
    ours = encode_pose_cdr(S.stamp[:40], S.position[:40], "phantom", S.quat[:40])
    for s, p, q, b in zip(S.stamp, S.position, S.quat, ours):
        stamp = {"sec": int(s // 10**9), "nanosec": int(s % 10**9)}
        ref = {
            "header": {"stamp": stamp, "frame_id": "phantom"},
            "pose": {"position": dict(zip("xyz", p)), "orientation": dict(zip("xyzw", q))},
        }
        assert b == enc(ref)
    st, pos, quat = cdr.decode_pose_stamped_cdr(ours)
    assert_array_equal(st, S.stamp[:40])
    assert_array_equal(pos, S.position[:40])
    assert_array_equal(quat, S.quat[:40])


# -- TF frames and pose errors --------------------------------------------------------------------


def test_tf_without_frame_lists_the_frames():
    stream, _, _, _ = _case("TFMessage")
    with pytest.raises(
        DataError,
        match=r"session.mcap: topic /tf: .* 2 child frames \(base -> stylus, base -> torso\); set data.frame",
    ):
        pose_samples(stream, path=FILE)
    with pytest.raises(
        DataError, match=r"no transform to child frame 'tip'; the topic has base -> stylus, base -> torso"
    ):
        pose_samples(stream, path=FILE, frame="tip")
    empty = _stream(
        "tf2_msgs/msg/TFMessage",
        [_m(STORE, "tf2_msgs/msg/TFMessage", transforms=[])] * 3,
        S.log_time[:3],
        topic="/tf",
    )
    with pytest.raises(DataError, match=r"topic /tf: .*no transforms in 3 messages"):
        pose_samples(empty, path=FILE)


def test_tf_with_a_single_frame_needs_no_frame():
    msgs = [
        _m(STORE, "tf2_msgs/msg/TFMessage", transforms=[_tf(STORE, s, "stylus", p, q)])
        for s, p, q in zip(S.stamp, S.position, S.quat)
    ]
    got = pose_samples(_stream("tf2_msgs/msg/TFMessage", msgs, S.log_time, topic="/tf"), path=FILE)
    assert got.frame == "stylus" and got.skipped == 0
    assert_array_equal(got.position, S.position)


def test_pose_errors_name_topic_type_and_fields():
    stream, _, _, _ = _case("TouchState")
    with pytest.raises(
        DataError,
        match=r"topic /phantom/state: unknown schema 'lab_msgs/msg/TouchState'; "
        r"expected geometry_msgs/msg/PoseStamped, .*set data.pose_field.*"
        r"its fields: header, pose, twist, buttons",
    ):
        pose_samples(stream, path=FILE)
    with pytest.raises(
        DataError,
        match=r"session.mcap: topic /phantom/state: lab_msgs/msg/TouchState message at log_time .* "
        r"has no field 'pose.pos'; pose has fields: position, orientation",
    ):
        pose_samples(stream, path=FILE, pose_field="pose.pos")
    with pytest.raises(
        DataError,
        match=r"field 'twist' is not a Pose, Transform, Point or Vector3 .*it has fields: linear, angular",
    ):
        pose_samples(stream, path=FILE, pose_field="twist")
    with pytest.raises(
        DataError,
        match=r"frame 'stylus' given, but pose_field names the transform; frame selects the child frame",
    ):
        pose_samples(stream, path=FILE, pose_field="pose", frame="stylus")
    b = _stream("std_msgs/msg/Bool", [_m(STORE, "std_msgs/msg/Bool", data=True)], [T0])
    with pytest.raises(DataError, match=r"frame 'tip' given, but the topic carries std_msgs/msg/Bool; frame"):
        pose_samples(b, path=FILE, frame="tip")
    with pytest.raises(
        DataError,
        match=r"unknown schema 'std_msgs/msg/Bool'; expected geometry_msgs/msg/PoseStamped.*"
        r"on the pose topic.*its fields: data",
    ):
        pose_samples(b, path=FILE)


def test_parse_field():
    assert parse_field("") == ()
    assert parse_field("data") == (("data", ()),)
    assert parse_field("state.buttons[1]") == (("state", ()), ("buttons", (1,)))
    assert parse_field("a[0][2].b") == (("a", (0, 2)), ("b", ()))
    for bad in ("a..b", "buttons[-1]", "1a", "a[x]", "a.b]"):
        with pytest.raises(ValueError, match="is not a field name with optional"):
            parse_field(bad)


# -- buttons --------------------------------------------------------------------------------------

PRESSED = np.array([0, 1, 1, 0, 1, 0], bool)
BT = T0 + np.arange(6, dtype=np.int64) * 250_000_000


def _button_case(name: str) -> tuple[TopicStream, str, bool]:
    """(stream, button_field, has a header) for one way of publishing the grey button."""
    v = PRESSED.astype(int)
    if name == "Bool":
        return (
            _stream("std_msgs/msg/Bool", [_m(STORE, "std_msgs/msg/Bool", data=bool(x)) for x in v], BT),
            "data",
            False,
        )
    if name == "OmniButtonEvent":
        msgs = [_m(STORE, "omni_msgs/msg/OmniButtonEvent", grey_button=int(x), white_button=0) for x in v]
        return _stream("omni_msgs/msg/OmniButtonEvent", msgs, BT), "grey_button", False
    if name == "Joy":
        msgs = [
            _m(
                STORE,
                "sensor_msgs/msg/Joy",
                header=_header(STORE, s),
                axes=np.zeros(6, np.float32),
                buttons=np.array([x, 1 - x], np.int32),
            )
            for s, x in zip(BT, v)
        ]
        return _stream("sensor_msgs/msg/Joy", msgs, BT + 1000), "buttons[0]", True
    if name == "TouchState":
        msgs = [_touch_state(STORE, s, (0, 0, 0), (0, 0, 0, 1), buttons=(1 - x, x)) for s, x in zip(BT, v)]
        return _stream("lab_msgs/msg/TouchState", msgs, BT + 1000), "buttons[1]", True
    if name == "Wrapped":
        msgs = [
            _m(
                STORE,
                "lab_msgs/msg/Wrapped",
                t=0.0,
                state=_touch_state(STORE, s, (0, 0, 0), (0, 0, 0, 1), buttons=(x, 0)),
            )
            for s, x in zip(BT, v)
        ]
        return _stream("lab_msgs/msg/Wrapped", msgs, BT + 1000), "state.buttons[0]", True
    if name == "Int8MultiArray":
        layout = _m(STORE, "std_msgs/msg/MultiArrayLayout", dim=[], data_offset=0)
        msgs = [
            _m(STORE, "std_msgs/msg/Int8MultiArray", layout=layout, data=np.array([0, x * 3], np.int8))
            for x in v
        ]
        return _stream("std_msgs/msg/Int8MultiArray", msgs, BT), "data[1]", False
    if name == "Joy-mcap":
        stream, field, _ = _button_case("Joy")
        joy = (
            "std_msgs/Header header\nfloat32[] axes\nint32[] buttons\n"
            + "=" * 80
            + "\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
        )
        return _mcap_decoded(stream, joy), field, True
    raise AssertionError(name)


@pytest.mark.parametrize(
    "name", ["Bool", "OmniButtonEvent", "Joy", "Joy-mcap", "TouchState", "Wrapped", "Int8MultiArray"]
)
def test_button_shapes(name):
    stream, field, stamped = _button_case(name)
    got = button_samples(stream, field, path=FILE)
    assert_array_equal(got.pressed, PRESSED)
    assert_array_equal(got.log_time, stream.log_time)
    if stamped:
        assert_array_equal(got.stamp, BT)
    else:
        assert got.stamp is None


def test_button_errors():
    stream, _, _ = _button_case("OmniButtonEvent")
    with pytest.raises(
        DataError,
        match=r"session.mcap: topic /phantom/pose: omni_msgs/msg/OmniButtonEvent message at log_time .* "
        r"has no field 'data'; it has fields: grey_button, white_button",
    ):
        button_samples(stream, "data", path=FILE)
    joy, _, _ = _button_case("Joy")
    with pytest.raises(
        DataError,
        match=r"sensor_msgs/msg/Joy message .*: field 'buttons' is an array of 2; index \[5\] is out of rang",
    ):
        button_samples(joy, "buttons[5]", path=FILE)
    with pytest.raises(
        DataError, match=r"button field 'buttons' is an array of 2; name one element, e.g. 'buttons\[0\]'"
    ):
        button_samples(joy, "buttons", path=FILE)
    with pytest.raises(DataError, match=r"button field 'axes\[0\]' is .*expected a bool or an integer"):
        button_samples(joy, "axes[0]", path=FILE)
    with pytest.raises(DataError, match=r"field 'grey_button' is a int; index \[0\] is out of range"):
        button_samples(stream, "grey_button[0]", path=FILE)


# -- joints and wrenches --------------------------------------------------------------------------

NAMES = ("waist", "shoulder", "elbow", "yaw", "pitch", "roll")


def _joint_states(
    names_per_msg: list[tuple[str, ...]], frame_id: str = "", extra: Callable[[int], int] = lambda i: 0
) -> tuple[TopicStream, np.ndarray]:
    rng = np.random.default_rng(len(names_per_msg))
    q = rng.normal(size=(len(names_per_msg), len(names_per_msg[0])))
    q.flat[: len(SPECIAL)] = SPECIAL
    msgs = [
        _m(
            STORE,
            "sensor_msgs/msg/JointState",
            header=_header(STORE, s, frame_id),
            name=list(n),
            position=row,
            velocity=np.zeros(extra(i)),
            effort=np.ones(extra(i)),
        )
        for i, (s, n, row) in enumerate(zip(S.stamp, names_per_msg, q))
    ]
    return _stream(
        "sensor_msgs/msg/JointState", msgs, S.log_time[: len(msgs)], topic="/phantom/joint_states"
    ), q


@pytest.mark.parametrize("frame_id", ["", "ab", "base_link"])
@pytest.mark.parametrize("names", [NAMES, ("a",), ("joint_angle_1", "joint_angle_2", "joint_angle_3")])
@pytest.mark.parametrize("extra", [0, 6])
def test_fast_joint_state_path_is_the_generic_decode_bit_for_bit(names, frame_id, extra):
    stream, q = _joint_states([names] * 80, frame_id, lambda i: extra)
    assert decode_joint_state_cdr(stream.raw) is not None  # fast path taken
    fast, generic = joint_samples(stream, path=FILE), joint_samples(stream, path=FILE, fast=False)
    assert fast.names == generic.names == names
    assert_array_equal(fast.stamp, generic.stamp)
    assert_array_equal(fast.stamp, S.stamp[:80])
    assert_array_equal(_bits(fast.position), _bits(generic.position))
    assert_array_equal(_bits(fast.position), _bits(q))


def test_joint_state_fallback_and_errors():
    stream, q = _joint_states([NAMES] * 50, extra=lambda i: i % 3)  # lengths differ: the generic path
    assert decode_joint_state_cdr(stream.raw) is None
    assert_array_equal(joint_samples(stream, path=FILE).position, q)
    renamed = [NAMES] * 20 + [("waist", "shoulder", "elbow", "yaw", "pitch", "rool")] * 5
    stream, _ = _joint_states(renamed)
    with pytest.raises(
        DataError,
        match=r"topic /phantom/joint_states: sensor_msgs/msg/JointState message at log_time .*: "
        r"joint names change \(\('waist', .*'rool'\) after",
    ):
        joint_samples(stream, path=FILE)
    short = _m(
        STORE,
        "sensor_msgs/msg/JointState",
        header=_header(STORE, T0),
        name=list(NAMES),
        position=np.zeros(3),
        velocity=np.zeros(0),
        effort=np.zeros(0),
    )
    with pytest.raises(DataError, match=r"3 positions for 6 joint names"):
        joint_samples(_stream("sensor_msgs/msg/JointState", [short], [T0]), path=FILE)
    b = _stream(
        "std_msgs/msg/Bool", [_m(STORE, "std_msgs/msg/Bool", data=True)], [T0], topic="/phantom/joint_states"
    )
    with pytest.raises(
        DataError,
        match=r"topic /phantom/joint_states: unknown schema 'std_msgs/msg/Bool'; "
        r"expected sensor_msgs/msg/JointState \(fields name, position\) on the joints topic; "
        r"its fields: data",
    ):
        joint_samples(b, path=FILE)


def test_wrench_fast_generic_and_wrong_type():
    g = "geometry_msgs/msg/"
    rng = np.random.default_rng(2)
    f, t = rng.normal(size=(100, 3)), rng.normal(size=(100, 3))
    msgs = [
        _m(
            STORE,
            g + "WrenchStamped",
            header=_header(STORE, s),
            wrench=_m(
                STORE, g + "Wrench", force=_xyz(STORE, g + "Vector3", a), torque=_xyz(STORE, g + "Vector3", b)
            ),
        )
        for s, a, b in zip(S.stamp, f, t)
    ]
    stream = _stream(g + "WrenchStamped", msgs, S.log_time[:100], topic="/phantom/wrench")
    for fast in (True, False):
        w = wrench_samples(stream, path=FILE, fast=fast)
        assert_array_equal(w.force, f)
        assert_array_equal(w.torque, t)
        assert_array_equal(w.stamp, S.stamp[:100])
    pose, _, _, _ = _case("PoseStamped")
    pose.topic = "/phantom/wrench"
    with pytest.raises(
        DataError,
        match=r"session.mcap: topic /phantom/wrench: unknown schema 'geometry_msgs/msg/PoseStamped'; "
        r"expected geometry_msgs/msg/WrenchStamped, geometry_msgs/msg/Wrench on the wrench topic; "
        r"its fields: header, pose",
    ):
        wrench_samples(pose, path=FILE)
