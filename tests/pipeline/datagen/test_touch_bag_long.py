"""The long Touch session (``idmp-touch-bag OUT --seconds S``): one demonstration, read back as the pipeline
reads a bag, of the asked duration and within the stated speed; deterministic per seed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.datagen import touch_bag
from pipeline.logs.sources import expand
from pipeline.processing.data_section import read_recording
from pipeline.processing.segment import segment
from pipeline.tools.inspect_logs import compose_config

SECONDS = 20.0


def _bytes(bag: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(bag.iterdir())}


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("long") / "session"
    assert touch_bag.main([str(out), "--seconds", f"{SECONDS:g}", "--seed", "0"]) == 0
    return out


def test_reads_back_as_one_demonstration_of_the_asked_duration(bag):
    cfg = compose_config(["data=bags", "data.button_field=grey_button"])
    (recording,) = expand([str(bag)])
    log = read_recording(recording, cfg.data)
    (demo,) = segment(log, min_samples=cfg.data.min_samples)
    assert demo.t[-1] - demo.t[0] == pytest.approx(SECONDS, abs=0.5)
    rate = (len(demo.t) - 1) / (demo.t[-1] - demo.t[0])
    assert rate == pytest.approx(touch_bag.LONG_RATE_HZ, rel=0.01)
    v = touch_bag.pen_speed(demo.t, demo.position)
    # what the driver published (sensor noise included) stays within the stated bound, and comes near it
    assert 0.6 * touch_bag.PEAK_SPEED < v.max() <= touch_bag.PEAK_SPEED + 0.005
    # several strokes over the workspace, the pen lifted a few mm between them
    span = np.ptp(demo.position, axis=0)
    assert span[0] > 0.12 and span[1] > 0.06 and 0.002 < span[2] < 0.01


def test_several_hand_sized_strokes_started_and_ended_at_rest():
    s = touch_bag.long_session(SECONDS, seed=0)
    assert len(s.shapes) >= 5
    v = touch_bag.pen_speed(s.t, s.truth, window_s=0.002)
    assert v.max() <= touch_bag.PEAK_SPEED
    held = np.flatnonzero(s.held)
    rest = int(touch_bag.REST_S * touch_bag.LONG_RATE_HZ) - 5
    assert v[held[:rest]].max() < 1e-9 and v[held[-rest:]].max() < 1e-9  # the rests align trims
    accel = np.diff(s.truth, 2, axis=0) * touch_bag.LONG_RATE_HZ**2
    assert np.linalg.norm(accel, axis=1).max() <= touch_bag.PEAK_ACCELERATION * 1.01


def test_same_seed_same_bytes_other_seed_other_bytes(bag, tmp_path):
    again = touch_bag.write_long_touch_bag(tmp_path / "session", SECONDS, seed=0)
    assert _bytes(again) == _bytes(bag)
    other = touch_bag.write_long_touch_bag(tmp_path / "other" / "session", SECONDS, seed=1)
    assert _bytes(other)["session.mcap"] != _bytes(bag)["session.mcap"]


def test_long_mode_refuses_the_short_modes_options(capsys, tmp_path):
    with pytest.raises(SystemExit):
        touch_bag.main([str(tmp_path / "x"), "--seconds", "20", "--shape", "Sine"])
    with pytest.raises(SystemExit):
        touch_bag.main([str(tmp_path / "x"), "--seed", "1"])
    assert "--seconds" in capsys.readouterr().err
