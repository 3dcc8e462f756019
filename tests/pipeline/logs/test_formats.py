"""The formats agree: one session written as a single MCAP, a rosbag2 directory (MCAP and sqlite3 storage,
split), a Humble ``.db3`` without definitions and a ROS 1 ``.bag`` -- each by rosbags' own writers, and by
mcap-ros2-support's -- gives the demonstrations the button marks, sample for sample, whatever the offset
between the driver's clock and the log time."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from pipeline.logs.reader import read_log
from pipeline.processing.segment import segment
from tests.bag_fixtures import FORMATS, make_session, session_series, write_recording

#: Header stamps 3 ms behind the log time (a driver's latency); a device clock counting from its start.
OFFSETS = {"synced": 0, "stamps 3 ms behind": -3_000_000, "device clock": -1_699_999_990_000_000_000}


def _button_marks(s):
    """The sample indices of each press-release pair, on the log clock: the truth the cut must give."""
    presses, releases = s.button_log_ns[s.pressed], s.button_log_ns[~s.pressed]
    return [np.flatnonzero((s.log_ns >= a) & (s.log_ns <= b)) for a, b in zip(presses, releases)]


@pytest.fixture(scope="module")
def sessions():
    base = make_session(2000, seed=3)
    # wider button intervals than make_session's random ones: demonstrations of a few hundred samples
    k = np.array([100, 700, 900, 1800])
    base = dataclasses.replace(
        base, button_log_ns=base.log_ns[k] + 1, pressed=np.array([True, False, True, False])
    )
    shifted = {}
    for name, offset in OFFSETS.items():
        shifted[name] = dataclasses.replace(base, stamp_ns=base.stamp_ns + offset)
    return shifted


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("clock", list(OFFSETS))
def test_every_format_gives_the_demonstrations_the_button_marks(tmp_path, sessions, fmt, clock):
    s = sessions[clock]
    splits = {"splits": 2} if fmt.startswith("rosbag2") else {}
    path = write_recording(tmp_path / "session", session_series(s), fmt, **splits)
    log = read_log(path)
    demos = segment(log, min_samples=20)
    marks = _button_marks(s)
    assert len(demos) == len(marks) == 2
    for demo, idx in zip(demos, marks):
        assert_array_equal(demo.position, s.position[idx])
        assert_array_equal(demo.orientation, s.orientation[idx])
        # sample times are the header stamps (the default data.stamp=header), from the first stamp
        assert_array_equal(np.round(demo.t * 1e9).astype(np.int64), s.stamp_ns[idx] - s.stamp_ns.min())
    median = np.median(s.stamp_ns - s.log_ns) * 1e-9
    assert abs(log.clock_offset_s - median) < 1e-9


def test_the_formats_agree_with_each_other(tmp_path, sessions):
    s = sessions["device clock"]
    logs = {fmt: read_log(write_recording(tmp_path / fmt, session_series(s), fmt)) for fmt in FORMATS}
    first = logs["mcap"]
    for fmt, log in logs.items():
        assert_array_equal(log.t, first.t, err_msg=fmt)
        assert_array_equal(log.log_t, first.log_t, err_msg=fmt)
        assert_array_equal(log.position, first.position, err_msg=fmt)
        assert_array_equal(log.button_t, first.button_t, err_msg=fmt)
