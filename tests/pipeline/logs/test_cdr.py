"""The ROS 2 CDR codec (pipeline.logs.cdr): the fast PoseStamped path against mcap-ros2-support
bit for bit, and bags written by mcap-ros2-support's own writer."""

from __future__ import annotations

import numpy as np
import pytest
from mcap.records import Schema
from mcap_ros2._dynamic import serialize_dynamic
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer as Ros2Writer
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.logs.cdr import MSGDEFS, decode_pose_cdr, encode_pose_cdr
from pipeline.logs.haptic_log import POSE_STAMPED
from pipeline.logs.reader import read_log
from pipeline.runtime.errors import DataError
from tests._data_helpers import T0, write_cdr_file


@pytest.fixture(scope="module")
def cdr_file(tmp_path_factory):
    return write_cdr_file(tmp_path_factory.mktemp("cdr") / "log.mcap")


def test_fast_pose_decoder_equals_generic_decoder(cdr_file):
    fast = read_log(cdr_file, pose_decoder="fast")
    generic = read_log(cdr_file, pose_decoder="generic")
    assert_array_equal(fast.t, generic.t)
    assert_array_equal(fast.position, generic.position)


@pytest.mark.parametrize("frame_id", ["", "a", "abc", "abcd", "abcde", "phantom_base", "x" * 13])
def test_pose_cdr_layout_matches_mcap_ros2(frame_id):
    rng = np.random.default_rng(1)
    stamps = T0 + np.sort(rng.integers(0, 10**10, 50))
    pos = rng.normal(size=(50, 3))
    enc = serialize_dynamic(POSE_STAMPED, MSGDEFS[POSE_STAMPED])[POSE_STAMPED]
    ours = encode_pose_cdr(stamps, pos, frame_id)
    for s, p, b in zip(stamps, pos, ours):
        stamp = {"sec": int(s // 10**9), "nanosec": int(s % 10**9)}
        orientation = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
        ref = enc(
            {
                "header": {"stamp": stamp, "frame_id": frame_id},
                "pose": {"position": dict(zip("xyz", p)), "orientation": orientation},
            }
        )
        assert b == ref
    schema = Schema(id=1, name=POSE_STAMPED, encoding="ros2msg", data=MSGDEFS[POSE_STAMPED].encode())
    dec = DecoderFactory().decoder_for("cdr", schema)
    st, xyz = decode_pose_cdr(ours)
    for i, b in enumerate(ours):
        m = dec(b)
        assert st[i] == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
        assert tuple(xyz[i]) == (m.pose.position.x, m.pose.position.y, m.pose.position.z)


def test_reads_a_bag_written_by_mcap_ros2_writer(tmp_path):
    """A rosbag2-style file from mcap-ros2-support's own writer; stamps differ from log_time."""
    p = tmp_path / "ros2.mcap"
    button_def = "int32 grey_button\nint32 white_button\n"
    with open(p, "wb") as fh, Ros2Writer(fh) as w:
        pose_schema = w.register_msgdef(POSE_STAMPED, MSGDEFS[POSE_STAMPED])
        btn_schema = w.register_msgdef("omni_msgs/msg/OmniButtonEvent", button_def)
        for i in range(200):
            stamp = T0 + i * 1_000_000
            w.write_message(
                "/phantom/pose",
                pose_schema,
                {
                    "header": {
                        "stamp": {"sec": stamp // 10**9, "nanosec": stamp % 10**9},
                        "frame_id": "base",
                    },
                    "pose": {
                        "position": {"x": 0.001 * i, "y": -0.002 * i, "z": 0.5},
                        "orientation": {"w": 1.0},
                    },
                },
                log_time=stamp + 300_000,
            )  # received 0.3 ms after the stamp
        for k, (i, g) in enumerate([(20, 1), (150, 0)]):
            w.write_message(
                "/phantom/button",
                btn_schema,
                {"grey_button": g, "white_button": 0},
                log_time=T0 + i * 1_000_000,
                sequence=k,
            )
    log = read_log(p, button_field="grey_button")
    i = np.arange(200)
    assert_allclose(log.t, i * 1e-3, rtol=0, atol=1e-12)  # from header.stamp, not log_time
    assert_allclose(log.position, np.column_stack([0.001 * i, -0.002 * i, np.full(200, 0.5)]), rtol=0, atol=0)
    # the button (no header) is on the log clock, which starts at the first pose's log time
    assert_allclose(log.button_t, [0.0197, 0.1497], rtol=0, atol=1e-12)
    assert_allclose(log.log_t, i * 1e-3, rtol=0, atol=1e-12)
    assert_allclose(log.clock_offset_s, -0.3e-3, rtol=0, atol=1e-12)
    assert_array_equal(log.button_pressed, [True, False])
    assert log.topics_found["/phantom/button"] == "omni_msgs/msg/OmniButtonEvent"
    with pytest.raises(DataError, match=r"/phantom/button.*no field 'data'"):
        read_log(p)
