"""read_log (pipeline.logs.reader): CDR round trips, topics missing, unknown schemas and encodings (the
file lists are tests/pipeline/logs/test_sources.py)."""

from __future__ import annotations

import pytest
from mcap.writer import Writer as McapWriter

from pipeline.datagen.make_data import lasa_log
from pipeline.logs.haptic_log import POSE_STAMPED, Topics
from pipeline.logs.reader import read_log
from pipeline.logs.writer import write_log
from pipeline.runtime.errors import DataError
from tests._data_helpers import ALL_TOPICS, T0, assert_same_log, synthetic_log, write_cdr_file


@pytest.fixture(scope="module")
def cdr_file(tmp_path_factory):
    return write_cdr_file(tmp_path_factory.mktemp("reader") / "log.mcap")


# ---------------------------------------------------------------- round trips


def test_cdr_round_trip_gives_back_every_sample(cdr_file):
    back = read_log(cdr_file, ALL_TOPICS)
    assert_same_log(synthetic_log(), back)
    assert back.topics_found == {
        "/phantom/pose": POSE_STAMPED,
        "/phantom/button": "std_msgs/msg/Bool",
        "/phantom/wrench": "geometry_msgs/msg/WrenchStamped",
        "/phantom/joint_states": "sensor_msgs/msg/JointState",
    }


def test_demo_log_round_trip(tmp_path):
    log, _ = lasa_log("Angle")
    write_log(tmp_path / "a.mcap", log)
    assert_same_log(log, read_log(tmp_path / "a.mcap"), force=False, joints=False)


# ---------------------------------------------------------------- topics and schemas


def test_pose_topic_missing_lists_the_topics(cdr_file):
    with pytest.raises(
        DataError,
        match=r"pose topic '/omni/pose' not found.*topics in the file: "
        r"/phantom/pose \[geometry_msgs/msg/PoseStamped\], /phantom/button",
    ):
        read_log(cdr_file, Topics(pose="/omni/pose"))


def test_required_optional_topic_missing(tmp_path):
    p = tmp_path / "nf.mcap"
    write_log(p, synthetic_log(force=False, joints=False))
    with pytest.raises(DataError, match=r"wrench topic '/phantom/wrench' not found"):
        read_log(p, ALL_TOPICS, required=("pose", "wrench"))
    assert read_log(p, ALL_TOPICS).force is None


def _custom_file(path, *, schema_name, schema_encoding, message_encoding, data=b"\x00\x01\x00\x00"):
    with open(path, "wb") as fh:
        w = McapWriter(fh)
        w.start()
        sid = w.register_schema(schema_name, schema_encoding, b"string data\n")
        cid = w.register_channel("/phantom/pose", message_encoding, sid)
        w.add_message(cid, log_time=T0, publish_time=T0, data=data)
        w.finish()


def test_unknown_schema(tmp_path):
    p = tmp_path / "s.mcap"
    _custom_file(p, schema_name="std_msgs/msg/String", schema_encoding="ros2msg", message_encoding="cdr")
    with pytest.raises(
        DataError,
        match=r"s.mcap: topic /phantom/pose: unknown schema 'std_msgs/msg/String'; "
        r"expected geometry_msgs/msg/PoseStamped",
    ):
        read_log(p)


def test_unknown_message_encoding(tmp_path):
    p = tmp_path / "e.mcap"
    _custom_file(p, schema_name=POSE_STAMPED, schema_encoding="protobuf", message_encoding="protobuf")
    with pytest.raises(DataError, match=r"topic /phantom/pose: unknown message encoding 'protobuf'"):
        read_log(p)


def test_unknown_schema_encoding(tmp_path):
    p = tmp_path / "e.mcap"
    _custom_file(p, schema_name=POSE_STAMPED, schema_encoding="ros2idl", message_encoding="cdr")
    with pytest.raises(
        DataError,
        match=r"topic /phantom/pose: cannot parse the recording's ros2idl definition "
        r"of geometry_msgs/msg/PoseStamped",
    ):
        read_log(p)


@pytest.mark.parametrize(
    ("topics", "message"),
    [
        (
            Topics(wrench="/phantom/pose"),
            r"unknown schema .geometry_msgs/msg/PoseStamped.; expected .*WrenchStamped.* on the wrench topic",
        ),
        (Topics(joints="/phantom/button"), r"std_msgs/msg/Bool.*expected.*JointState"),
    ],
)
def test_a_topic_of_the_wrong_type_is_named(cdr_file, topics, message):
    with pytest.raises(DataError, match=message):
        read_log(cdr_file, topics)
