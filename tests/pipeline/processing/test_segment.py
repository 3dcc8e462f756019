"""Segmentation by button and by motion onset."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.datagen.make_data import lasa_log
from pipeline.logs.haptic_log import HapticLog
from pipeline.processing.segment import onset_intervals, segment
from pipeline.runtime.errors import DataError
from tests._data_helpers import T0, motion_profile


def _log(t, x, button_t=(), pressed=()):
    return HapticLog(
        path="test.mcap",
        t=t,
        position=x,
        force=None,
        joints=None,
        joint_names=(),
        button_t=np.asarray(button_t, float),
        button_pressed=np.asarray(pressed, bool),
        topics_found={},
        time_origin_ns=T0,
    )


@pytest.fixture(scope="module")
def lasa():
    return lasa_log("Angle")


def test_button_segments_hold_each_demonstration(lasa):
    log, truth = lasa
    demos = segment(log, min_samples=500)
    assert len(demos) == 7
    for k, (d, tr) in enumerate(zip(demos, truth)):
        assert d.index == k and d.source == log.path
        assert d.t[0] <= tr.t_start and d.t[-1] >= tr.t_start + tr.stroke.t[-1]
        # the press comes during the rest before the stroke, the release during the rest after
        assert tr.t_start - d.t[0] == pytest.approx(0.3, abs=0.01)
        assert np.all(np.diff(d.t) >= 0)


def test_button_pressed_never_released():
    t = np.arange(1000) * 1e-3
    log = _log(t, np.zeros((1000, 3)), [0.1, 0.4, 0.6], [True, False, True])
    with pytest.raises(DataError, match=r"test.mcap: button pressed at t = 0.600 s and never released"):
        segment(log, min_samples=10)


def test_bouncing_press_extends_one_demonstration_and_stray_release_is_ignored():
    t = np.arange(1000) * 1e-3
    log = _log(
        t, np.zeros((1000, 3)), [0.05, 0.1, 0.12, 0.5, 0.7, 0.9], [False, True, True, False, True, False]
    )
    demos = segment(log, min_samples=10)
    assert [(round(d.t[0], 3), round(d.t[-1], 3)) for d in demos] == [(0.1, 0.5), (0.7, 0.9)]


def test_demonstration_shorter_than_min_samples():
    t = np.arange(1000) * 1e-3
    log = _log(t, np.zeros((1000, 3)), [0.1, 0.2, 0.5, 0.9], [True, False, True, False])
    with pytest.raises(
        DataError,
        match=(
            r"demonstration 0 \(t = 0.100 .. 0.200 s, by button press/release\) has 101 samples; "
            r"expected at least min_samples = 200"
        ),
    ):
        segment(log, min_samples=200)


def _two_reaches(noise=2e-5, seed=0):
    t = np.arange(6000) * 1e-3
    a, b = np.zeros(3), np.array([0.1, 0.05, 0.0])
    x = motion_profile(t, 1.0, 2.0, a, b) + motion_profile(t, 3.5, 4.5, np.zeros(3), a - b)
    return t, x + np.random.default_rng(seed).normal(0, noise, x.shape)


def test_onset_segmentation_finds_each_motion():
    t, x = _two_reaches()
    demos = segment(_log(t, x), min_samples=100, onset_speed=0.005)
    assert len(demos) == 2
    # min-jerk speed passes 5 mm/s ~ 2.3% of the way in: onset within 50 ms of the true start
    assert_allclose([d.t[0] for d in demos], [1.0, 3.5], atol=0.06)
    assert_allclose([d.t[-1] for d in demos], [2.0, 4.5], atol=0.06)
    assert all(d.force is None for d in demos)


def test_onset_used_when_button_ignored(lasa):
    log, truth = lasa
    by_motion = segment(
        dataclasses.replace(log, button_t=np.zeros(0), button_pressed=np.zeros(0, bool)),
        min_samples=100,
        onset_speed=0.005,
    )
    # each demonstration and each pen-up transit between them moves: 7 + 6 intervals
    assert len(by_motion) == 13
    for d, tr in zip(by_motion[::2], truth):
        assert d.t[0] <= tr.t_start + 0.05


def test_hysteresis_and_debounce():
    t = np.arange(4000) * 1e-3
    # one reach with a 0.1 s near-stop in the middle: one demonstration, not two
    x = motion_profile(t, 1.0, 1.6, np.zeros(3), np.array([0.05, 0, 0])) + motion_profile(
        t, 1.7, 2.3, np.zeros(3), np.array([0.05, 0, 0])
    )
    assert len(onset_intervals(t, x, onset_speed=0.005)) == 1
    # speed hovering around the threshold: a 6 mm/s drift with noise stays one interval
    drift = np.column_stack([0.006 * t, np.zeros_like(t), np.zeros_like(t)])
    noisy = drift + np.random.default_rng(1).normal(0, 2e-6, drift.shape)
    assert len(onset_intervals(t, noisy, onset_speed=0.005)) == 1
    # a 30 ms twitch is not a demonstration
    twitch = motion_profile(t, 1.0, 1.03, np.zeros(3), np.array([0.001, 0, 0]))
    assert onset_intervals(t, twitch, onset_speed=0.005) == []


def test_no_motion_no_button_is_an_error():
    t = np.arange(2000) * 1e-3
    x = np.random.default_rng(0).normal(0, 2e-5, (2000, 3))
    with pytest.raises(DataError, match=r"test.mcap: no demonstration found by motion onset"):
        segment(_log(t, x), min_samples=10)
