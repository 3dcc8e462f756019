"""The align maths on signals with known answers, and LASA against the dataset itself."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.interpolate import CubicSpline

from pipeline.datagen.make_data import lasa_log
from pipeline.logs.haptic_log import HapticLog
from pipeline.logs.reader import read_log
from pipeline.logs.writer import write_log
from pipeline.processing.preprocess import AlignedDemo, AlignParams, align, align_styles, rotation_between
from pipeline.processing.segment import Demonstration, segment
from pipeline.runtime.errors import DataError
from tests._data_helpers import motion_profile, synthetic_log

A, W = 0.03, 2 * np.pi  # a 1 Hz sine of 3 cm


def _demo(t, x, index=0):
    return Demonstration(
        source="test.mcap", index=index, t=np.asarray(t, float), position=np.asarray(x, float), force=None
    )


def _sine(t):
    """Odd about t = 0 and t = 2 s, as the filter's odd-extension padding assumes."""
    return np.column_stack([A * np.sin(W * t), 0.5 * A * np.sin(2 * W * t), 0.3 * A * np.sin(W * t)])


@pytest.mark.parametrize("derivative", ["savgol", "spline"])
def test_sine_derivatives_match_closed_form(derivative):
    t = np.arange(2001) * 1e-3  # one full period: odd about both ends, filter edges are exact
    a = align(_demo(t, _sine(t)), AlignParams(derivative=derivative, idle_speed=1e-3))
    assert a.t[0] == 0 and len(a.t) == 1000
    assert_allclose(np.diff(a.t), a.t[1] - a.t[0], rtol=1e-9)
    assert a.report["trimmed_s"] == (0.0, 0.0)
    tt = a.t
    v = np.column_stack([A * W * np.cos(W * tt), A * W * np.cos(2 * W * tt), 0.3 * A * W * np.cos(W * tt)])
    acc = -(W**2) * _sine(tt) * np.array([1, 4, 1])
    assert_allclose(a.x, _sine(tt), atol=1e-6)
    assert_allclose(a.xd, v, atol=2e-4 * A * W)
    # savgol (cubic, 15 points = 30 ms) is biased by ~(omega * half-window)^2 / 12: 0.25 % at 2 Hz
    assert_allclose(a.xdd, acc, atol=3e-3 * np.abs(acc).max())


def test_derivatives_are_consistent_with_position():
    t = np.arange(3000) * 1e-3
    x = motion_profile(t, 0.5, 2.5, np.zeros(3), np.array([0.05, -0.02, 0.01]))
    a = align(_demo(t, x), AlignParams())
    assert_allclose(a.xd, np.gradient(a.x, a.t, axis=0), atol=1e-3 * np.abs(a.xd).max())
    assert_allclose(a.xdd, np.gradient(a.xd, a.t, axis=0), atol=2e-2 * np.abs(a.xdd).max())


@pytest.mark.parametrize("motion_s", [2.0, 15.0, 40.0])
def test_an_auto_grid_has_100_points_per_second_of_motion(motion_s: float) -> None:
    t = np.arange(int((motion_s + 2.0) * 1000) + 1) * 1e-3
    x = motion_profile(t, 1.0, 1.0 + motion_s, np.zeros(3), np.array([0.1, 0.05, 0.0]))
    a = align(_demo(t, x), AlignParams(n_samples="auto"))
    # the duration kept: the motion less the slow ends of a minimum-jerk profile, cut with the rests
    assert 0.9 * motion_s < a.t[-1] <= motion_s
    n = len(a.t)
    assert n == max(1000, int(np.ceil(100 * a.t[-1])) + 1)
    assert n == 1000 if motion_s == 2.0 else n > 100 * 0.9 * motion_s
    assert_allclose(np.diff(a.t), a.t[-1] / (n - 1), rtol=1e-9)


def test_idle_time_is_trimmed():
    t = np.arange(3000) * 1e-3
    x = motion_profile(t, 0.8, 2.0, np.zeros(3), np.array([0.1, 0.0, 0.0])) + np.random.default_rng(0).normal(
        0, 2e-5, (3000, 3)
    )
    a = align(_demo(t, x), AlignParams())
    before, after = a.report["trimmed_s"]
    # the rests are 0.8 s and 1 s; min-jerk leaves (and reaches) a point slowly: within the noise
    # for ~30 ms, which is cut with the rest, and no more
    assert 0.8 <= before < 0.84 and 0.96 < after <= 1.0
    assert a.report["t_start"] == pytest.approx(before)
    assert a.t[-1] == pytest.approx(a.report["duration_s"])
    assert_allclose(a.x[0], [0, 0, 0], atol=3e-5)
    assert_allclose(a.x[-1], [0.1, 0, 0], atol=3e-5)


def test_gap_is_filled():
    t = np.arange(2001) * 1e-3
    keep = np.ones(len(t), bool)
    keep[700:730] = False  # 30 dropped samples: a 31 ms hole
    a = align(_demo(t[keep], _sine(t[keep])), AlignParams(idle_speed=1e-3))
    assert a.report["gaps_filled"] == 1
    assert a.report["max_interval_s"] == pytest.approx(0.031)
    assert_allclose(a.x, _sine(a.t), atol=2e-6)


def test_gap_longer_than_max_gap():
    t = np.arange(2001) * 1e-3
    keep = (t < 0.7) | (t > 0.8)
    with pytest.raises(
        DataError,
        match=(
            r"test.mcap: demonstration 0: gap of 0.1020 s after t = 0.699000 s"
            r".*expected at most max_gap = 0.05 s"
        ),
    ):
        align(_demo(t[keep], _sine(t[keep])), AlignParams())


def test_nonfinite_refused_or_dropped():
    t = np.arange(2001) * 1e-3
    x = _sine(t)
    x[[300, 301, 1500], 1] = [np.nan, np.inf, np.nan]
    with pytest.raises(
        DataError,
        match=(
            r"demonstration 0: 3 non-finite sample\(s\) \(first at t = 0.300000 s, sample 300: "
            r"position \[0.0285317, nan, 0.00855951\]\).*align.drop_nonfinite=true drops them"
        ),
    ):
        align(_demo(t, x), AlignParams())
    a = align(_demo(t, x), AlignParams(drop_nonfinite=True, idle_speed=1e-3))
    assert a.report["n_nonfinite_dropped"] == 3
    assert_allclose(a.x, _sine(a.t), atol=2e-6)


def test_time_going_backwards_refused_or_dropped():
    t = np.arange(2001) * 1e-3
    x = _sine(t)
    t_bad = t.copy()
    t_bad[1000] = 0.9985  # a clock glitch
    with pytest.raises(
        DataError, match=r"time goes backwards at sample 1000: t = 0.998500 s after 0.999000 s"
    ):
        align(_demo(t_bad, x), AlignParams())
    a = align(_demo(t_bad, x), AlignParams(drop_backwards=True, idle_speed=1e-3))
    assert a.report["n_backwards_dropped"] == 1
    assert_allclose(a.x, _sine(a.t), atol=2e-6)


def test_duplicated_stamps_dropped():
    t = np.arange(2001) * 1e-3
    rep = np.ones(len(t), int)
    rep[[10, 500, 501]] = 2
    a = align(_demo(np.repeat(t, rep), np.repeat(_sine(t), rep, axis=0)), AlignParams(idle_speed=1e-3))
    assert a.report["n_duplicates_dropped"] == 3
    assert_allclose(a.x, _sine(a.t), atol=1e-6)


def test_nan_in_a_log_is_refused_naming_the_file(tmp_path):
    log = synthetic_log(force=False, joints=False)
    log.position[300, 0] = np.nan  # a device fault, written and read back as NaN
    write_log(tmp_path / "fault.mcap", log)
    (d, _) = segment(read_log(tmp_path / "fault.mcap"), min_samples=100)
    with pytest.raises(
        DataError, match=r"fault.mcap: demonstration 0: 1 non-finite sample\(s\) \(first at t = 0.300000 s"
    ):
        align(d, AlignParams())


def _reaches_log(n_reaches: int = 3) -> HapticLog:
    """A log without a button: ``n_reaches`` 1 s minimum-jerk reaches of 6 cm, 1.5 s of rest between."""
    t = np.arange(int((1.5 + 2.5 * n_reaches) * 1000)) * 1e-3
    x = np.zeros((len(t), 3))
    for k in range(n_reaches):
        step = np.array([0.06, 0.03, 0.0]) * (-1) ** k
        x += motion_profile(t, 1.5 + 2.5 * k, 2.5 + 2.5 * k, np.zeros(3), step)
    x += np.random.default_rng(0).normal(0, 1e-5, x.shape)
    log = synthetic_log(force=False, joints=False)
    return dataclasses.replace(
        log, t=t, position=x, button_t=np.zeros(0), button_pressed=np.zeros(0, bool), force=None, joints=None
    )


def test_a_nan_position_in_a_log_is_refused_with_its_sample_and_time(tmp_path):
    """One NaN position in a recording cut by motion onset: every demonstration is still found (the NaN
    does not end the motion), and align names the file, the demonstration, the sample and its time, and
    ``align.drop_nonfinite=true`` -- not the millimetres hint of positions that are merely large."""
    log = _reaches_log()
    clean = segment(log, min_samples=100)
    log.position[2000, 1] = np.nan  # t = 2.000 s, in the middle of the first reach (a device fault)
    write_log(tmp_path / "fault.mcap", log)
    demos = segment(read_log(tmp_path / "fault.mcap"), min_samples=100)
    assert len(demos) == len(clean) == 3
    assert_allclose([(d.t[0], d.t[-1]) for d in demos], [(d.t[0], d.t[-1]) for d in clean], atol=0.02)
    first = demos[0]
    i = int(np.flatnonzero(np.isnan(first.position[:, 1]))[0])
    assert first.t[i] == pytest.approx(2.0, abs=1e-9)
    with pytest.raises(DataError) as refused:
        align(first, AlignParams())
    message = str(refused.value)
    assert message.startswith(f"{tmp_path / 'fault.mcap'}: demonstration 0: 1 non-finite sample(s) ")
    assert f"(first at t = 2.000000 s, sample {i}: position [" in message and ", nan, " in message
    assert "align.drop_nonfinite=true drops them" in message
    assert "position_scale" not in message and "millimetres" not in message
    kept = align(first, AlignParams(drop_nonfinite=True))
    assert kept.report["n_nonfinite_dropped"] == 1 and np.all(np.isfinite(kept.x))
    for d in demos[1:]:  # the reaches after the fault are whole
        assert np.all(np.isfinite(align(d, AlignParams()).x))


def test_an_inf_position_is_not_taken_for_millimetres(tmp_path):
    """Read back, an inf position passes the units check (which judges the finite positions) and is
    refused by align with its sample and time, like a NaN."""
    log = _reaches_log()
    log.position[2000, 0] = np.inf
    write_log(tmp_path / "inf.mcap", log)
    first = segment(read_log(tmp_path / "inf.mcap"), min_samples=100)[0]
    with pytest.raises(
        DataError, match=r"1 non-finite sample\(s\) \(first at t = 2\.000000 s, sample \d+: position \[inf, "
    ):
        align(first, AlignParams())


def test_only_nonfinite_positions_say_so_when_no_motion_is_found():
    log = _reaches_log(1)
    log.position[:] = np.nan
    with pytest.raises(
        DataError,
        match=(
            r"no demonstration found by motion onset \(speed > 0.005 m/s\); 4000 of 4000 position samples "
            r"are non-finite \(the first is sample 0 of the log, at t = 0.000000 s\)"
        ),
    ):
        segment(log, min_samples=100)


def test_no_motion():
    t = np.arange(1000) * 1e-3
    with pytest.raises(DataError, match=r"no motion faster than idle_speed = 0.005 m/s"):
        align(_demo(t, np.zeros((1000, 3))), AlignParams())


def test_lasa_aligned_agrees_with_the_dataset(tmp_path):
    """Recorded handwriting through the whole chain (write, read, segment, align): < 0.05 mm RMS."""
    for shape in ("Angle", "Sine"):
        log, truth = lasa_log(shape)
        write_log(tmp_path / f"{shape}.mcap", log)
        demos = segment(read_log(tmp_path / f"{shape}.mcap"), min_samples=500)
        assert len(demos) == 7
        for d, tr in zip(demos, truth):
            a = align(d, AlignParams())
            # the dataset's own positions at the aligned times; the pen rests before and after
            tt = np.clip(a.t + a.report["t_start"] - tr.t_start, 0, tr.stroke.t[-1])
            ref = CubicSpline(tr.stroke.t, tr.stroke.x, axis=0)(tt)
            rms = np.sqrt(np.mean(np.sum((a.x - ref) ** 2, axis=1)))
            assert rms < 5e-5, (shape, d.index, rms)
            assert a.report["duration_s"] > 0.8 * tr.stroke.t[-1]


def _aligned(x, t):
    xd = np.gradient(x, t, axis=0)
    return AlignedDemo("s", 0, t, x, xd, np.gradient(xd, t, axis=0), {})


def test_align_styles_common_start_goal_similarity():
    t = np.linspace(0, 1, 500)
    u = t[:, None]
    d1 = _aligned(np.hstack([u * 0.1, 0.02 * np.sin(np.pi * u), 0 * u]), t)
    d2 = _aligned(np.array([0.01, 0.02, 0.0]) + np.hstack([u * 0.05, 0.04 * u, 0.01 * np.sin(np.pi * u)]), t)
    S, G = np.array([0.0, 0.0, 0.0]), np.array([0.08, 0.0, 0.0])
    out = align_styles([d1, d2], start=S, goal=G)
    for d, o in zip([d1, d2], out):
        assert_allclose(o.x[0], S, atol=1e-15)
        assert_allclose(o.x[-1], G, atol=1e-15)
        # a similarity: all distances scale by the same factor
        s = o.report["style_transform"]["scale"]
        assert_allclose(
            np.linalg.norm(np.diff(o.x, axis=0), axis=1),
            s * np.linalg.norm(np.diff(d.x, axis=0), axis=1),
            rtol=1e-9,
        )
        assert_allclose(o.xd, np.gradient(o.x, t, axis=0), atol=1e-12)
    default = align_styles([d1, d2])
    assert_allclose(default[0].x[0], (d1.x[0] + d2.x[0]) / 2)
    assert_allclose(default[1].x[-1], (d1.x[-1] + d2.x[-1]) / 2)


@pytest.mark.parametrize("b", [[0, 1, 0], [-1, 0, 0], [1, 1e-9, 0], [0.3, -0.2, 0.9]])
def test_rotation_between(b):
    a = np.array([1.0, 0, 0])
    R = rotation_between(a, b)
    assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1)
    assert_allclose(R @ a, np.asarray(b) / np.linalg.norm(b), atol=1e-12)
