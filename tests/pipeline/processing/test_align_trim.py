"""The idle trim cuts the waiting, not the slow approach: the goal (the aligned demonstration's last
sample) stays within the sensor noise of the demonstrated rest position."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.datagen.make_data import NOISE_M, QUANTUM_M
from pipeline.logs.reader import read_log
from pipeline.processing.preprocess import AlignParams, align, rest_start
from pipeline.processing.segment import Demonstration, segment
from tests._data_helpers import motion_profile

#: The rms 3-D noise of one sample: what "within the sensor noise" means here (0.035 mm).
NOISE_3D = NOISE_M * np.sqrt(3)
#: The committed logs hold the pen at rest for 0.3 s inside each button interval, at both ends.
REST_S = 0.25


def _rest_means(t: np.ndarray, x: np.ndarray, seconds: float = REST_S) -> tuple[np.ndarray, np.ndarray]:
    """The demonstrated rest positions: the mean raw sample of the first and of the last ``seconds``."""
    return x[t <= t[0] + seconds].mean(axis=0), x[t >= t[-1] - seconds].mean(axis=0)


def _slow_approach(t: np.ndarray) -> np.ndarray:
    """Rest 0.4 s, a 10 cm reach in 1 s, a slow 6 mm approach over 2.5 s (peak 3.6 mm/s, below
    ``idle_speed``), rest: noiseless."""
    a, b, g = np.zeros(3), np.array([0.1, 0.0, 0.0]), np.array([0.1, 0.006, 0.0])
    return motion_profile(t, 0.4, 1.4, a, b) + motion_profile(t, 1.4, 3.9, np.zeros(3), g - b)


def _slow_approach_demo(seed: int = 0) -> Demonstration:
    """:func:`_slow_approach` at 1 kHz for 4.4 s (a 0.5 s final rest), with 0.02 mm noise per axis
    on a 2^-16 m grid."""
    t = np.arange(4400) * 1e-3
    x = _slow_approach(t) + np.random.default_rng(seed).normal(0.0, NOISE_M, (len(t), 3))
    x = np.round(x / QUANTUM_M) * QUANTUM_M
    return Demonstration(source="synthetic", index=seed, t=t, position=x, force=None)


def _speed(t: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.gradient(_slow_approach(t), t, axis=0), axis=1)


@pytest.mark.parametrize("seed", range(5))
def test_a_slow_approach_is_kept_and_the_waiting_cut(seed: int) -> None:
    demo = _slow_approach_demo(seed)
    params = AlignParams()
    approach = (demo.t > 1.45) & (demo.t < 3.9)
    assert _speed(demo.t)[approach].max() < params.idle_speed  # "idle" by speed, yet 6 mm long
    a = align(demo, params)
    start, goal = _rest_means(demo.t, demo.position, 0.3)
    assert np.linalg.norm(a.x[-1] - goal) < NOISE_3D
    assert np.linalg.norm(a.x[0] - start) < NOISE_3D
    head, tail = a.report["trimmed_s"]
    # the rests (0.4 s, 0.5 s) are cut, less the wait until the filtered noise first comes close to
    # the rest position ...
    assert tail > 0.42 and head > 0.32
    # ... and of the motion only what lies within the noise of the rest (min-jerk ends very slowly)
    ideal = _slow_approach(np.array([head, demo.t[-1] - tail]))
    assert np.linalg.norm(ideal[0] - _slow_approach(demo.t[:1])[0]) < NOISE_3D
    assert np.linalg.norm(ideal[1] - _slow_approach(demo.t[-1:])[0]) < NOISE_3D
    assert a.report["duration_s"] > 3.0  # the reach and the slow approach (3.5 s from rest to rest)


def test_the_speed_rule_before_it_cut_the_approach() -> None:
    """Why the rule changed, and that the old one is still there (``trim="speed"``): it keeps only
    what moves faster than idle_speed, so the goal lands where the 6 mm approach began."""
    t = np.arange(4400) * 1e-3
    last_fast = np.flatnonzero(_speed(t) > AlignParams().idle_speed)[-1]
    assert t[last_fast] < 1.5
    demo = _slow_approach_demo()
    a = align(demo, AlignParams(trim="speed"))
    goal = _rest_means(demo.t, demo.position, 0.3)[1]
    assert np.linalg.norm(a.x[-1] - goal) > 5.9e-3
    assert a.report["trimmed_s"][1] > 2.9  # the approach and the rest


def test_rest_start_cuts_nothing_when_the_motion_runs_to_the_end() -> None:
    x = np.column_stack([np.linspace(0, 0.04, 200), np.zeros(200), np.zeros(200)])  # 0.2 mm a step
    assert rest_start(x, 7.5e-5) == 199
    assert rest_start(x[::-1], 7.5e-5) == 199


def test_rest_start_leaves_the_filters_end_out() -> None:
    """The last samples up to 0.09 mm off (the filter converging to a noisy last raw sample), left
    out as the ``edge``: the rest is found whole."""
    rng = np.random.default_rng(1)
    x = np.vstack([np.linspace([0.0, 0, 0], [0.01, 0, 0], 300), np.full((300, 3), [0.01, 0, 0])])
    x[300:] += rng.normal(0, 5e-6, (300, 3))
    x[-4:] += np.array([[0, 1e-5, 0], [0, 3e-5, 0], [0, 6e-5, 0], [0, 9e-5, 0]])
    i = rest_start(x, 7.5e-5, edge=5)
    assert 299 <= i < 320
    assert np.linalg.norm(x[i] - [0.01, 0, 0]) < 2e-5


def _worm(data_root: Path) -> list[Demonstration]:
    return segment(read_log(data_root / "lasa" / "Worm.mcap"), min_samples=20)


def test_lasa_worm_goal_within_noise_of_the_rest(data_root: Path) -> None:
    """LASA Worm (slow final approaches; the speed rule moved its goals by up to 0.4 mm)."""
    for d in _worm(data_root):
        a = align(d, AlignParams())
        start, goal = _rest_means(d.t, d.position)
        assert np.linalg.norm(a.x[-1] - goal) < NOISE_3D, d.index
        assert np.linalg.norm(a.x[0] - start) < NOISE_3D, d.index
        head, tail = a.report["trimmed_s"]
        assert 0.2 < tail < 0.45 and 0.2 < head < 0.45, (d.index, head, tail)  # the 0.3 s rests cut


@pytest.mark.slow
def test_every_committed_goal_within_noise_of_its_rest(data_root: Path) -> None:
    """Every demonstration under data/ (LASA 30 x 7, letters, obstacle), read as ``ingest`` reads it."""
    shifts = []
    for path in sorted(data_root.glob("*/*.mcap")):
        if path.parent.name == "json_example":
            continue
        for d in segment(read_log(path), min_samples=20):
            a = align(d, AlignParams())
            shifts.append(np.linalg.norm(a.x[-1] - _rest_means(d.t, d.position)[1]))
    assert len(shifts) == 237
    assert max(shifts) < NOISE_3D
