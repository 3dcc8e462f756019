"""One clock (pipeline.logs.reader + pipeline.processing.segment): the button and the samples are compared on
the log
time all topics share, whatever the driver stamps its headers with; the offset is measured; time going
backwards stays in file order for align to refuse; a truncation inside a demonstration loses only it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from mcap.writer import Writer as McapWriter
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.datagen.make_data import lasa_log
from pipeline.logs.cdr import MSGDEFS, encode_pose_cdr
from pipeline.logs.haptic_log import POSE_STAMPED
from pipeline.logs.reader import read_log
from pipeline.logs.writer import write_log
from pipeline.processing import preprocess, segment
from pipeline.runtime.errors import DataError
from tests._data_helpers import REPO, T0

#: The device's own clock: seconds since it was switched on, far from the host's log time.
DEVICE_CLOCK_NS = 12_500_000_000


@pytest.fixture(scope="module")
def angle():
    return lasa_log("Angle")[0]


def _demos(path, **kw):
    return segment.segment(read_log(path, **kw), min_samples=20)


def _with_log_clock(log, stamp_origin_ns: int):
    """``log`` as a recorder saw it: received at its own times on the host's clock (log time, which the
    button, having no header, is on), its header stamps counted from ``stamp_origin_ns`` instead."""
    return dataclasses.replace(
        log,
        time_origin_ns=stamp_origin_ns,
        log_t=np.asarray(log.t, float).copy(),
        log_origin_ns=log.time_origin_ns,
    )


@pytest.mark.parametrize(
    "stamp_origin", [T0 - 3_000_000, DEVICE_CLOCK_NS], ids=["stamps 3 ms behind log time", "device clock"]
)
def test_clock_offsets_cut_the_demonstrations_the_button_marks(tmp_path, angle, stamp_origin):
    same, shifted = tmp_path / "same.mcap", tmp_path / "shifted.mcap"
    write_log(same, angle)
    write_log(shifted, _with_log_clock(angle, stamp_origin))
    want, got = _demos(same), _demos(shifted)
    assert len(got) == len(want) == 7
    for a, b in zip(want, got):
        assert_array_equal(a.position, b.position)
        assert_allclose(b.t - b.t[0], a.t - a.t[0], rtol=0, atol=1e-9)
    hlog = read_log(shifted)
    assert_allclose(hlog.clock_offset_s, (stamp_origin - angle.time_origin_ns) * 1e-9, atol=1e-9)


def test_sample_times_from_log_time_on_request(tmp_path, angle):
    p = tmp_path / "device.mcap"
    write_log(p, _with_log_clock(angle, DEVICE_CLOCK_NS))
    by_header, by_log = read_log(p), read_log(p, stamp="log")
    assert by_header.time_origin_ns == DEVICE_CLOCK_NS
    assert by_log.time_origin_ns == angle.time_origin_ns
    assert_allclose(by_log.t, by_header.t, atol=1e-9)
    with pytest.raises(ValueError, match="stamp must be 'header' or 'log'"):
        read_log(p, stamp="device")


def _raw_pose_file(path, stamps_ns, position):
    """A PoseStamped topic written in the order given (mcap's writer does not sort), log time = stamp."""
    with open(path, "wb") as fh:
        w = McapWriter(fh)
        w.start()
        sid = w.register_schema(POSE_STAMPED, "ros2msg", MSGDEFS[POSE_STAMPED].encode())
        cid = w.register_channel("/phantom/pose", "cdr", sid)
        for s, data in zip(stamps_ns, encode_pose_cdr(stamps_ns, position)):
            w.add_message(cid, log_time=int(s), publish_time=int(s), data=data)
        w.finish()


def test_a_clock_step_back_stays_in_file_order_and_align_refuses_it(tmp_path):
    n = 400
    stamps = T0 + np.arange(n, dtype=np.int64) * 1_000_000
    stamps[200:] -= 50_000_000  # the clock steps back 50 ms, log time with it
    x = np.column_stack([np.linspace(0, 0.05, n), np.zeros(n), np.zeros(n)])
    p = tmp_path / "step.mcap"
    _raw_pose_file(p, stamps, x)
    log = read_log(p, button_field="data")
    assert_array_equal(log.position, x)  # file order: nothing interleaved
    assert log.t[200] < log.t[199]
    demo = segment.Demonstration("step", 0, log.t, log.position, None)
    with pytest.raises(DataError, match=r"time goes backwards at sample 200"):
        preprocess.align(demo)
    kept = preprocess.align(demo, preprocess.AlignParams(drop_backwards=True, idle_speed=1e-4))
    # 150..198 ms come after 199 ms: 49 backwards; 199 ms again is a duplicated stamp
    assert (kept.report["n_backwards_dropped"], kept.report["n_duplicates_dropped"]) == (49, 1)


def _cut_inside_a_demonstration(raw: bytes, tmp_path):
    """The first of a series of cuts that falls inside a demonstration (the button pressed, unreleased)."""
    for fraction in np.arange(0.3, 0.95, 0.05):
        p = tmp_path / f"cut{fraction:.2f}.mcap"
        p.write_bytes(raw[: int(len(raw) * fraction)])
        with pytest.warns(UserWarning, match="salvaged"):
            log = read_log(p)
        if log.button_pressed[-1]:
            return p
    raise AssertionError("no cut fell inside a demonstration")


def test_salvaging_a_cut_inside_a_demonstration_keeps_the_complete_ones(tmp_path):
    full_path = REPO / "data" / "lasa" / "Angle.mcap"
    full = _demos(full_path)
    p = _cut_inside_a_demonstration(full_path.read_bytes(), tmp_path)
    with pytest.warns(UserWarning) as caught:
        got = _demos(p)
    messages = [str(w.message) for w in caught]
    dropped = [m for m in messages if "cut by the break" in m]
    assert len(dropped) == 1 and f"kept the {len(got)} complete one(s)" in dropped[0]
    assert 0 < len(got) < len(full)
    for a, b in zip(full, got):
        assert_array_equal(a.position, b.position)


def test_json_example_needs_its_button_field(tmp_path):
    p = REPO / "data" / "json_example" / "lasa_Angle.mcap"
    with pytest.raises(
        DataError, match=r"buttons have no key 'data'; they have \['grey'\].*data.button_field"
    ):
        read_log(p)
    demos = _demos(p, button_field="grey")
    want = _demos(REPO / "data" / "lasa" / "Angle.mcap")
    assert len(demos) == len(want) == 7
    for a, b in zip(want, demos):
        assert_array_equal(a.position, b.position)


def test_json_log_without_buttons_is_cut_by_motion_onset(tmp_path, angle):
    p = tmp_path / "nobutton.json.mcap"
    log = dataclasses.replace(angle, button_t=np.zeros(0), button_pressed=np.zeros(0, bool))
    write_log(p, log, encoding="json")
    assert len(_demos(p)) >= 1  # no button in any sample: motion onset, not an error
