"""The shapes agree, end to end: one session recorded as PoseStamped, Vector3Stamped, a nested state message
(``data.pose_field``), TF (``data.frame``) and joints only (``data.kinematics``), each written to a bag and
read by ``read_log`` + ``segment``, gives the PoseStamped version's demonstrations: exactly where the data
is the same, within 0.1 mm through the forward kinematics."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from pipeline.logs.haptic_log import Topics
from pipeline.logs.reader import read_log
from pipeline.processing.segment import segment
from pipeline.robots.haptic_devices import device
from pipeline.runtime.errors import DataError
from tests.bag_fixtures import Series, make_session, session_series, write_recording

TOUCH_STATE = "std_msgs/Header header\ngeometry_msgs/Pose pose\ngeometry_msgs/Twist twist\nint32[] buttons\n"
MODEL = device("geomagic_touch")
GIMBAL = [np.pi, -0.7, 0.0]


@pytest.fixture(scope="module")
def session():
    s = make_session(3000, seed=5, offset_ns=-4_000_000)
    k = np.array([200, 1200, 1500, 2800])
    # circles about a mid-workspace point of the Touch, so the joints-only version is reachable
    centre = MODEL.forward([[0.0, 0.6, -0.3]])[0][0]
    t = (s.log_ns - s.log_ns[0]) * 1e-9
    path = centre + 0.03 * np.column_stack(
        [np.cos(2 * np.pi * t), np.sin(2 * np.pi * t), 0.3 * np.sin(4 * np.pi * t)]
    )
    return dataclasses.replace(
        s, position=path, button_log_ns=s.log_ns[k] + 1, pressed=np.array([True, False, True, False])
    )


def _header(stamp, frame="phantom_base"):
    return {"stamp": {"sec": int(stamp) // 10**9, "nanosec": int(stamp) % 10**9}, "frame_id": frame}


def _xyz(p):
    return dict(zip("xyz", map(float, p)))


def _xyzw(q):
    return dict(zip("xyzw", map(float, q)))


def _series(s, shape):
    """The session's pose topic in ``shape``, with the Bool button topic of the PoseStamped version."""
    button = [x for x in session_series(s) if x.topic == "/phantom/button"]
    rows = list(zip(s.log_ns, s.stamp_ns, s.position, s.orientation))
    if shape == "PoseStamped":
        return session_series(s)
    if shape == "Vector3Stamped":
        msgs = [(int(lt), {"header": _header(st), "vector": _xyz(p)}) for lt, st, p, _ in rows]
        return [Series("/phantom/pose", "geometry_msgs/msg/Vector3Stamped", msgs), *button]
    if shape == "TouchState":
        msgs = [
            (
                int(lt),
                {
                    "header": _header(st),
                    "pose": {"position": _xyz(p), "orientation": _xyzw(q)},
                    "buttons": [0, 0],
                },
            )
            for lt, st, p, q in rows
        ]
        return [Series("/phantom/pose", "lab_msgs/msg/TouchState", msgs), *button]
    if shape == "TF":

        def tf(st, p, q):
            return [
                {
                    "header": _header(st, "world"),
                    "child_frame_id": "phantom_base",
                    "transform": {"translation": _xyz([0, 0, 0]), "rotation": _xyzw([0, 0, 0, 1])},
                },
                {
                    "header": _header(st, "phantom_base"),
                    "child_frame_id": "stylus",
                    "transform": {"translation": _xyz(p), "rotation": _xyzw(q)},
                },
            ]

        msgs = [(int(lt), {"transforms": tf(st, p, q)}) for lt, st, p, q in rows]
        return [Series("/phantom/pose", "tf2_msgs/msg/TFMessage", msgs), *button]
    assert shape == "joints"
    q = np.column_stack([MODEL.inverse(s.position), np.tile(GIMBAL, (len(s.position), 1))])
    msgs = [
        (int(lt), {"header": _header(st, ""), "name": list(MODEL.joint_names), "position": row.tolist()})
        for lt, st, row in zip(s.log_ns, s.stamp_ns, q)
    ]
    return [Series("/phantom/joint_states", "sensor_msgs/msg/JointState", msgs), *button]


OPTIONS = {
    "PoseStamped": {},
    "Vector3Stamped": {},
    "TouchState": {"pose_field": "pose"},
    "TF": {"frame": "stylus"},
    "joints": {"kinematics": "geomagic_touch", "topics": Topics(joints="/phantom/joint_states")},
}


@pytest.mark.parametrize("fmt", ["rosbag2-mcap", "humble-db3"])
@pytest.mark.parametrize("shape", list(OPTIONS))
def test_every_shape_gives_the_pose_sessions_demonstrations(tmp_path, session, fmt, shape):
    reference = segment(
        read_log(write_recording(tmp_path / "ref", _series(session, "PoseStamped"), fmt)), min_samples=20
    )
    path = write_recording(
        tmp_path / shape, _series(session, shape), fmt, custom={"lab_msgs/msg/TouchState": TOUCH_STATE}
    )
    options = dict(OPTIONS[shape])
    if shape == "TouchState" and fmt == "humble-db3":  # a Humble bag carries no definitions: the user's
        msg_dir = tmp_path / "lab_msgs" / "msg"
        msg_dir.mkdir(parents=True)
        (msg_dir / "TouchState.msg").write_text(TOUCH_STATE)
        with pytest.raises(DataError, match=r"unknown message type lab_msgs/msg/TouchState.*data.msg_paths"):
            read_log(path, **options)
        options["msg_paths"] = [str(msg_dir)]
    demos = segment(read_log(path, **options), min_samples=20)
    assert len(demos) == len(reference) == 2
    for got, want in zip(demos, reference):
        assert_array_equal(got.t, want.t)
        if shape == "joints":
            assert np.abs(got.position - want.position).max() < 1e-4  # 0.1 mm
        else:
            assert_array_equal(got.position, want.position)
        if shape in ("PoseStamped", "TouchState", "TF"):
            assert_array_equal(got.orientation, want.orientation)
        elif shape == "Vector3Stamped":
            assert got.orientation is None


def test_joints_only_error_is_within_a_micrometre(tmp_path, session):
    """What the 0.1 mm bound leaves: the round trip through the inverse and forward kinematics."""
    path = write_recording(tmp_path / "j", _series(session, "joints"), "rosbag2-mcap")
    log = read_log(path, **OPTIONS["joints"])
    assert np.abs(log.position - session.position).max() < 1e-9
    assert log.pose_source == "forward kinematics (geomagic_touch) of /phantom/joint_states"
