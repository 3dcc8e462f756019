"""Device models of joints-only haptic drivers (pipeline.robots.haptic_devices): the forward kinematics
against a recording of a real Geomagic Touch, against Ubitrack's published formula and against the
driver's URDF (pybullet, and a double-precision chain of the URDF's own transforms); the inverse
kinematics round trip; a joints-only version of a pose session."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation

from pipeline.logs.shapes import joint_samples
from pipeline.logs.stream import TopicStream
from pipeline.robots import haptic_devices as kinematics
from pipeline.robots.haptic_devices import DEVICES, device, quaternion_from_matrix

URDF = Path(kinematics.__file__).with_name("devices") / "omni_description.urdf"

#: WPI-AIM/ros_geomagic geomagic_control/geomagic1_2016-11-29-21-49-47.bag (BSD), a real Touch at
#: 100 Hz: /Geomagic/joint_states (waist, shoulder, elbow; float32 in the driver) and
#: /Geomagic/end_effector_pose (HD_CURRENT_POSITION x, y, z, mm, float32), same header.seq.  48 of the
#: 2126 samples where the arm moved, evenly spaced (not chosen by error); exact as float32.
RECORDING = """
-0 0.268889546 -0.639702439 0 -65.5107117 -88.1141968
-0.00287839212 0.539411187 -0.627428293 -0.295592815 -40.9911232 -65.6565552
-0.00781277847 0.688340902 -0.528198659 -0.970729113 -23.5822487 -44.1036415
0.0267279278 0.722615123 -0.328575522 4.0412879 -11.5899963 -17.1850662
0.0740158036 0.721799076 -0.207550943 12.2522755 -4.64371395 -3.11644816
-0.0452318788 0.736896098 -0.21042335 -7.49508095 -2.33218622 -2.75951123
-0.437515616 0.755257249 -0.17458874 -72.1311874 3.26480842 -14.1408424
-0.572388828 0.765865982 -0.132631719 -94.8018494 8.28726292 -21.2207584
-0.577323258 0.535738945 -0.0471624434 -96.7438278 -26.3262501 -19.8216801
-0.504541039 0.464742303 -0.0617380142 -82.9061127 -39.5504532 -18.215826
-0.0365967005 0.464742303 -0.157497376 -5.83719015 -43.9888077 -8.92077255
0.188329086 0.463110209 -0.111856699 30.9258156 -42.2861099 -6.08444977
0.319090337 0.458621919 -0.0869940817 52.7001534 -41.8614311 -8.83632469
0.318679154 0.561852634 -0.118914634 53.2641525 -26.0883656 -6.90635872
0.314567149 0.770762265 -0.203540862 51.7666283 3.78557539 -9.24954033
0.308399171 0.890314102 -0.21266377 50.843483 23.1128178 -8.74755478
0.0485214703 0.938461244 -0.2652933 7.85511589 26.6569614 -6.5875721
-0.0986877307 0.945397675 -0.277527034 -15.8286152 26.7621078 -8.48012638
-0.142686009 0.822581649 -0.268807292 -22.8734055 7.66257429 -9.1335144
-0.133639634 0.621016502 -0.18704322 -21.9213753 -20.0474319 -5.29420424
-0.175170735 0.500648677 -0.0927545428 -29.6062298 -35.052433 -1.06868923
-0.414488494 0.464334279 0.0022379458 -72.1739426 -36.0291252 -4.31013346
-0.489737868 0.474126935 0.018116951 -85.452919 -33.2854462 -8.04106617
-0.48028031 0.490856022 0.0144274533 -84.1602631 -30.4775658 -6.80380344
-0.502485037 0.512889445 0.00298863649 -87.6392288 -27.2113762 -8.87069988
-0.604462385 0.637337565 -0.135721505 -97.3483734 -14.2212048 -27.4099846
-0.840079308 0.724655271 -0.258083045 -119.02282 -7.35224628 -61.6806107
-0.807183444 0.760153592 -0.290321469 -113.418716 -3.66824961 -59.7683868
-0.525512159 0.853591681 -0.444067597 -70.6054459 1.52535009 -46.596386
-0.162423566 0.930708706 -0.5187397 -21.5140476 8.10932922 -37.0604057
0.215879411 0.942133486 -0.465781599 29.8956585 12.7007914 -32.024868
0.411198884 0.929892659 -0.3879354 59.3632774 15.996417 -32.2135887
0.550184131 0.752401054 -0.223075867 86.1058426 -0.620247304 -27.9658108
0.566632092 0.485959709 -0.0837703645 91.3136215 -37.0774269 -24.8263798
0.364322215 0.284394562 -0.0203432143 58.0072098 -67.9633026 -16.2380505
-0.0238495357 0.247672155 0.0106743723 -3.8954401 -72.8841476 -5.04696798
-0.314155966 0.310508251 0.0297431052 -52.9881783 -61.611042 -5.26732111
-0.441216409 0.530026555 -0.0548970997 -75.182457 -27.8133602 -9.15531445
-0.398862928 0.905003011 -0.121406198 -68.5438461 33.7576561 -5.7132206
-0.142686009 1.09065521 -0.128579199 -24.3155594 65.3701324 0.90498668
0.142274812 1.07719028 -0.137118578 24.2293243 62.1415024 0.798826635
0.298941582 0.814013124 -0.136770308 51.5742874 16.3817825 -0.997158647
0.240140155 0.509625256 -0.0919514298 40.5506363 -33.4817505 -2.74611092
0.036185503 0.394561738 -0.137437671 5.68042707 -54.355938 -11.4377804
-0.0513998605 0.426387817 -0.362004936 -6.6785326 -54.5721931 -38.5315552
-0.0559230484 0.44270888 -0.571474671 -5.77779913 -51.7703705 -65.1407776
-0.0493438654 0.337846041 -0.61738193 -4.39077377 -60.6242218 -79.4390564
-0 0.268889546 -0.639702439 0 -65.5107117 -88.1141968
"""


def _recording() -> tuple[np.ndarray, np.ndarray]:
    table = np.array([[np.float32(v) for v in line.split()] for line in RECORDING.split("\n") if line])
    table = table.astype(np.float32).astype(float)
    return table[:, :3], table[:, 3:] * 1e-3


def test_registry_names_and_aliases():
    assert device("phantom_omni") is device("geomagic_touch")
    assert device("geomagic_control") is device("geomagic_touch_wpi")
    assert {m.name for m in DEVICES.values()} == {"geomagic_touch", "geomagic_touch_wpi", "phantom_omni_urdf"}
    for m in DEVICES.values():
        assert m.joint_names == ("waist", "shoulder", "elbow", "yaw", "pitch", "roll")
        assert len(m.joint_signs) == len(m.zero_offsets) == 6 and m.doc
    with pytest.raises(ValueError, match=r"unknown haptic device model 'omni'; known: geomagic_control, "):
        device("omni")


def test_forward_reproduces_a_real_device():
    """The published joints of a real Touch give the position OpenHaptics reported, to its float32."""
    q, p_hd = _recording()
    pos, orientation = device("geomagic_touch_wpi").forward(q)
    assert orientation is None  # three joints: no gimbal
    err = np.linalg.norm(pos - p_hd, axis=1)
    assert err.max() < 2e-8, err.max()  # measured 8.2e-9 m; the recording's float32 is ~4e-9 m
    # the omni_state drivers' pose frame is (x, -z, y) of the same point
    pos2, _ = device("phantom_omni").forward(q)
    assert_allclose(pos2, p_hd[:, [0, 2, 1]] * [1, -1, 1], rtol=0, atol=2e-8)


def _ubitrack(th: np.ndarray, calib: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Ubitrack/tools_python_console utinteractiveconsole/plugins/calibration/algorithms/
    phantom_forward_kinematics.py, FWKinematicPhantom2 with identity angle corrections, transcribed."""
    l1 = l2 = 0.13335
    s1, s2, s3, s4, s5, s6 = np.sin(th).T
    c1, c2, c3, c4, c5, c6 = np.cos(th).T
    calx, caly, calz = calib
    trans = np.column_stack(
        [
            calx - s1 * (c2 * l1 + l2 * s3),
            -c3 * l2 + caly + l1 * s2 + l2,
            c1 * (c2 * l1 + l2 * s3) + calz - l1,
        ]
    )
    rot = np.array(
        [
            [
                c6 * (c1 * c4 + c3 * s1 * s4) + s6 * (-c5 * s1 * s3 - s5 * (-c1 * s4 + c3 * c4 * s1)),
                c6 * (c5 * s1 * s3 + s5 * (-c1 * s4 + c3 * c4 * s1)) + s6 * (c1 * c4 + c3 * s1 * s4),
                c5 * (c1 * s4 - c3 * c4 * s1) + s1 * s3 * s5,
            ],
            [
                -c6 * s3 * s4 + s6 * (-c3 * c5 + c4 * s3 * s5),
                c6 * (c3 * c5 - c4 * s3 * s5) - s3 * s4 * s6,
                c3 * s5 + c4 * c5 * s3,
            ],
            [
                c6 * (-c1 * c3 * s4 + c4 * s1) + s6 * (c1 * c5 * s3 - s5 * (-c1 * c3 * c4 - s1 * s4)),
                c6 * (-c1 * c5 * s3 + s5 * (-c1 * c3 * c4 - s1 * s4)) + s6 * (-c1 * c3 * s4 + c4 * s1),
                -c1 * s3 * s5 + c5 * (c1 * c3 * c4 + s1 * s4),
            ],
        ]
    )
    return trans, np.moveaxis(rot, -1, 0)


def test_closed_form_is_ubitracks_phantom_model():
    """Position and the factored rotation equal Ubitrack's expressions; the origin is moved by
    (0, -110, -35) mm, the OpenHaptics origin the recording shows."""
    model = device("geomagic_touch_wpi")
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, (500, 6))
    pos, quat = model.forward(q)
    trans, rot = _ubitrack(model.angles(q), (0.0, -0.110, -0.035))
    assert_allclose(pos, trans, rtol=0, atol=1e-15)
    assert_allclose(Rotation.from_quat(quat).as_matrix(), rot, rtol=0, atol=1e-14)


def test_the_stylus_rests_in_the_inkwell_the_right_way_up():
    """The recording's first sample (device in the inkwell, gimbal included): OpenHaptics' stylus z axis
    points from the tip back along the pen, so up (+y) and towards the user (+z)."""
    q = [-0.0, 0.26888955, -0.63970244, 3.14148624, -3.15347063, 3.15448276]
    _, quat = device("geomagic_touch_wpi").forward(q)
    z_axis = Rotation.from_quat(quat).as_matrix()[0, :, 2]
    assert z_axis[1] > 0.3 and z_axis[2] > 0.3


def _urdf_chain(q: np.ndarray) -> dict[str, np.ndarray]:
    """Link frames (N, 4, 4) of the shipped URDF in double precision, composed from its own joint
    origins (xyz, rpy = Rz Ry Rx) and axes: an implementation independent of the closed form."""
    root = ET.parse(URDF).getroot()
    n = len(q)
    frames = {"base": np.tile(np.eye(4), (n, 1, 1))}
    for k, j in enumerate(root.iter("joint")):
        origin, axis = j.find("origin"), j.find("axis")
        xyz = [float(v) for v in origin.get("xyz").split()]
        rpy = [float(v) for v in (origin.get("rpy") or "0 0 0").split()]
        fixed = np.eye(4)
        fixed[:3, :3] = Rotation.from_euler("ZYX", rpy[::-1]).as_matrix()
        fixed[:3, 3] = xyz
        move = np.tile(np.eye(4), (n, 1, 1))
        move[:, :3, :3] = Rotation.from_rotvec(
            np.outer(q[:, k], [float(v) for v in axis.get("xyz").split()])
        ).as_matrix()
        frames[j.find("child").get("link")] = frames[j.find("parent").get("link")] @ fixed @ move
    return frames


def _pybullet_links(q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    cid = pb.connect(pb.DIRECT)
    try:
        robot = pb.loadURDF(str(URDF), useFixedBase=True, physicsClientId=cid)
        info = [
            pb.getJointInfo(robot, i, physicsClientId=cid)
            for i in range(pb.getNumJoints(robot, physicsClientId=cid))
        ]
        joint = {i[1].decode(): i[0] for i in info}
        link = {i[12].decode(): i[0] for i in info}
        out: dict[str, list] = {"tip": [], "stylus": []}
        for row in q:
            for name, v in zip(device("phantom_omni_urdf").joint_names, row):
                pb.resetJointState(robot, joint[name], v, physicsClientId=cid)
            for name in out:
                s = pb.getLinkState(robot, link[name], computeForwardKinematics=True, physicsClientId=cid)
                out[name].append(np.r_[s[4], s[5]])
    finally:
        pb.disconnect(cid)
    return {k: (np.array(v)[:, :3], np.array(v)[:, 3:]) for k, v in out.items()}


def _tip_rotation(model, q: np.ndarray) -> np.ndarray:
    """The URDF 'tip' frame from the model's stylus frame: undo the roll joint and its rpy (pi, pi, 0)."""
    _, quat = model.forward(q)
    roll = Rotation.from_rotvec(np.outer(q[:, 5], [0, 1, 0])).as_matrix()
    return (
        Rotation.from_quat(quat).as_matrix()
        @ np.swapaxes(roll, 1, 2)
        @ Rotation.from_euler("xyz", [np.pi, np.pi, 0]).as_matrix().T
    )


def test_urdf_model_against_the_urdf():
    """``phantom_omni_urdf`` is the closed form with the URDF's numbers: the URDF's 'tip' link (gimbal
    centre) and frame, and its 'stylus' frame up to the URDF's pi = 3.14159."""
    model = device("phantom_omni_urdf")
    q = np.random.default_rng(7).uniform(-np.pi, np.pi, (300, 6))
    pos, quat = model.forward(q)
    chain = _urdf_chain(q)
    assert_allclose(pos, chain["tip"][:, :3, 3], rtol=0, atol=1e-15)
    assert_allclose(_tip_rotation(model, q), chain["tip"][:, :3, :3], rtol=0, atol=1e-14)
    assert_allclose(Rotation.from_quat(quat).as_matrix(), chain["stylus"][:, :3, :3], rtol=0, atol=1e-5)
    # pybullet computes in single precision here (float32 link states): 1e-7 relative
    links = _pybullet_links(q)
    assert_allclose(pos, links["tip"][0], rtol=0, atol=5e-8)
    assert_allclose(
        _tip_rotation(model, q), Rotation.from_quat(links["tip"][1]).as_matrix(), rtol=0, atol=2e-6
    )
    assert_allclose(
        Rotation.from_quat(quat).as_matrix(), Rotation.from_quat(links["stylus"][1]).as_matrix(), atol=1e-5
    )


@pytest.mark.parametrize("name", ["geomagic_touch", "geomagic_touch_wpi", "phantom_omni_urdf"])
def test_inverse_then_forward_round_trip(name):
    model = device(name)
    rng = np.random.default_rng(11)
    lo, hi = np.array(model.joint_limits).T
    q = rng.uniform(lo, hi, (20000, 3))
    p, _ = model.forward(q)
    q2 = model.inverse(p)
    assert_allclose(model.forward(q2)[0], p, rtol=0, atol=1e-12)
    th = model.angles(q)
    front = np.cos(th[:, 1]) * model.link_lengths[0] + np.sin(th[:, 2]) * model.link_lengths[1] > 1e-3
    assert front.mean() > 0.8
    assert_allclose(q2[front], q[front], rtol=0, atol=1e-9)


def test_inverse_refuses_an_unreachable_position():
    model = device("geomagic_touch")
    p = model.forward([[0.0, 0.5, 0.0]])[0] + [[0.0, 0.0, 0.4]]
    with pytest.raises(
        ValueError, match=r"geomagic_touch: 1 position\(s\) out of reach.*reach 0.00 to 266.70 mm"
    ):
        model.inverse(p)
    with pytest.raises(
        ValueError, match=r"joint positions must be \(N, 3\) or \(N, 6\) in the order waist, "
    ):
        model.forward(np.zeros((2, 4)))


def test_quaternion_from_matrix_against_scipy():
    rot = Rotation.random(5000, random_state=5)
    turns = Rotation.from_rotvec([[np.pi, 0, 0], [0, np.pi, 0], [0, 0, np.pi], [0, 0, -np.pi / 2], [0, 0, 0]])
    rot = Rotation.concatenate([rot, turns])
    q = quaternion_from_matrix(rot.as_matrix())
    assert np.all(q[:, 3] >= 0)
    assert_allclose(np.linalg.norm(q, axis=1), 1.0, rtol=0, atol=1e-15)
    assert_allclose(Rotation.from_quat(q).as_matrix(), rot.as_matrix(), rtol=0, atol=1e-14)
    ref = rot.as_quat() * np.where(rot.as_quat()[:, 3:] < 0, -1.0, 1.0)
    unique = ref[:, 3] > 1e-9  # a half turn has two quaternions with w = 0
    assert_allclose(q[unique], ref[unique], rtol=0, atol=1e-14)


def test_a_joints_only_session_gives_the_pose_session_back():
    """A 2 s, 1 kHz pose session (circles around a mid-workspace point, in the omni_state pose frame),
    made joints-only by the inverse kinematics, serialised as JointState CDR and read back."""
    model = device("geomagic_touch")
    t = np.arange(2000) * 1e-3
    centre = model.forward([[0.0, 0.6, -0.3]])[0][0]
    path = centre + 0.03 * np.column_stack(
        [np.cos(2 * np.pi * t), np.sin(2 * np.pi * t), 0.5 * np.sin(4 * np.pi * t)]
    )
    q = np.column_stack([model.inverse(path), np.tile([math.pi, -0.7, 0.0], (len(t), 1))])
    store = get_typestore(Stores.ROS2_HUMBLE)
    js, hdr, time = (
        store.types[n]
        for n in ("sensor_msgs/msg/JointState", "std_msgs/msg/Header", "builtin_interfaces/msg/Time")
    )
    stamps = 1_700_000_000_000_000_000 + np.round(t * 1e9).astype(np.int64)
    raw = [
        bytes(
            store.serialize_cdr(
                js(
                    header=hdr(stamp=time(sec=int(s // 10**9), nanosec=int(s % 10**9)), frame_id=""),
                    name=list(model.joint_names),
                    position=row,
                    velocity=np.zeros(0),
                    effort=np.zeros(0),
                ),
                js.__msgtype__,
            )
        )
        for s, row in zip(stamps, q)
    ]
    stream = TopicStream(
        "/phantom/joint_states",
        js.__msgtype__,
        "cdr",
        stamps + 2_000_000,
        raw,
        lambda b: store.deserialize_cdr(b, js.__msgtype__),
    )
    samples = joint_samples(stream, path="session.mcap")
    assert samples.names == model.joint_names
    assert_array_equal(samples.stamp, stamps)
    pos, quat = model.forward(samples.position)
    err = np.linalg.norm(pos - path, axis=1).max()
    assert err < 1e-4, err  # the brief's bound (0.1 mm); measured about 1e-16 m
    assert err < 1e-12
    assert quat.shape == (len(t), 4)
