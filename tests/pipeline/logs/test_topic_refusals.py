"""What a new user's first wrong guesses about a real bag are told (issue 21's findings): a named button
topic the bag lacks, a pose topic absent beside joint states, a ``pose_field`` on an array of numbers.
Each bag is written here, with rosbags' or mcap-ros2-support's writers (:mod:`tests.bag_fixtures`)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pipeline.logs.haptic_log import Topics
from pipeline.logs.reader import read_log
from pipeline.robots.haptic_devices import DEVICES
from pipeline.runtime.errors import DataError
from tests.bag_fixtures import T0, Series, make_session, session_series, write_recording
from tests.conftest import REPO, env

#: The WPI geomagic_control driver's names (WPI-AIM/ros_geomagic): no button topic in its bag.
WPI = Topics(pose="/Geomagic/pose", button=None, joints="/Geomagic/joint_states")
JOINT_NAMES = ("waist", "shoulder", "elbow", "yaw", "pitch", "roll")


def _pose_only_bag(path: Path, fmt: str) -> Path:
    """A pose on ``/Geomagic/pose`` and nothing else: the bag has no button."""
    return write_recording(path, session_series(make_session(400, seed=3), WPI), fmt)


def _joints_only_bag(path: Path, fmt: str) -> Path:
    """Joint states on ``/Geomagic/joint_states`` and no pose topic (a joints-only driver)."""
    q = np.random.default_rng(0).normal(0, 0.3, (50, len(JOINT_NAMES)))
    msgs = [
        (T0 + k * 1_000_000, {"name": list(JOINT_NAMES), "position": row.tolist()}) for k, row in enumerate(q)
    ]
    return write_recording(path, [Series("/Geomagic/joint_states", "sensor_msgs/msg/JointState", msgs)], fmt)


def _array_pose_bag(path: Path, fmt: str) -> Path:
    """A pose published as seven numbers (position + quaternion) in a ``Float64MultiArray``."""
    msgs = [(T0 + k * 1_000_000, {"data": [0.01 * k, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]}) for k in range(20)]
    return write_recording(path, [Series("/Geomagic/pose", "std_msgs/msg/Float64MultiArray", msgs)], fmt)


# ---------------------------------------------------------------- a named button topic the bag lacks


@pytest.mark.parametrize("fmt", ["mcap", "rosbag1"])
def test_a_named_button_topic_the_bag_lacks_is_refused_listing_the_topics(tmp_path, fmt):
    bag = _pose_only_bag(tmp_path / "wpi", fmt)
    with pytest.raises(
        DataError,
        match=r"button topic '/Geomagic/button' not found \(or has no messages\); topics in the file: "
        r"/Geomagic/pose \[geometry_msgs/msg/PoseStamped\]\. Set data\.topics\.button to the button's "
        r"topic, or data\.topics\.button=null to cut at motion onset",
    ):
        read_log(bag, Topics(pose="/Geomagic/pose", button="/Geomagic/button"))


def test_the_default_button_topic_may_be_absent(tmp_path):
    """``/phantom/button`` is the schema's default, not a choice: a bag without it (the JSON example,
    WPI's bag) is cut at motion onset, as before."""
    bag = _pose_only_bag(tmp_path / "wpi", "mcap")
    log = read_log(bag, Topics(pose="/Geomagic/pose"))
    assert len(log.button_t) == 0 and len(log.t) == 400


def test_a_named_button_topic_the_bag_lacks_exits_2_through_the_app(tmp_path):
    bag = _pose_only_bag(tmp_path / "wpi", "rosbag2-mcap")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline",
            f"run_root={tmp_path / 'runs'}",
            "progress=false",
            "record=false",
            "experiment=own",
            "stage=[ingest]",
            f"data.files=[{bag}]",
            "data.topics.pose=/Geomagic/pose",
            "data.topics.button=/Geomagic/button",
        ],
        cwd=REPO,
        env=env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2, proc.stderr
    assert "button topic '/Geomagic/button' not found" in proc.stderr
    assert "/Geomagic/pose [geometry_msgs/msg/PoseStamped]" in proc.stderr
    assert "Traceback" not in proc.stderr


# ---------------------------------------------------------------- no pose topic, joint states beside


@pytest.mark.parametrize("fmt", ["rosbag2-sqlite3", "rosbag1"])
def test_a_missing_pose_beside_joint_states_names_the_kinematics_route(tmp_path, fmt):
    bag = _joints_only_bag(tmp_path / "joints", fmt)
    devices = ", ".join(sorted(DEVICES))
    with pytest.raises(DataError) as info:
        read_log(bag, Topics())
    message = str(info.value)
    assert "pose topic '/phantom/pose' not found" in message
    assert "Set data.topics.pose" in message
    assert (
        "or compute the pose from the joint states: data.kinematics=<device> "
        f"data.topics.joints=/Geomagic/joint_states, <device> one of {devices}"
    ) in message, message


def test_a_missing_pose_without_joint_states_names_only_the_pose_key(tmp_path):
    bag = _pose_only_bag(tmp_path / "wpi", "mcap")
    with pytest.raises(DataError, match=r"pose topic '/phantom/pose' not found") as info:
        read_log(bag, Topics(button=None))
    assert "data.kinematics" not in str(info.value)


# ---------------------------------------------------------------- pose_field on an array of numbers


@pytest.mark.parametrize("fmt", ["mcap", "rosbag1"])  # decoded as a list, as an ndarray
def test_a_pose_field_on_an_array_of_numbers_says_so(tmp_path, fmt):
    bag = _array_pose_bag(tmp_path / "array", fmt)
    topics = Topics(pose="/Geomagic/pose", button=None)
    with pytest.raises(
        DataError,
        match=re.escape(
            "field 'data' is an array of 7 numbers, not a Pose, Transform, Point or Vector3; expected "
            "a path to a message with fields position+orientation, translation+rotation or x, y, z"
        ),
    ):
        read_log(bag, topics, pose_field="data")
    with pytest.raises(
        DataError, match=re.escape("has no field 'data.x'; data is an array of 7 numbers, not a message")
    ):
        read_log(bag, topics, pose_field="data.x")
