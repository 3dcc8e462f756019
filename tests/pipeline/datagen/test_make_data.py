"""The generated demonstration logs: determinism, content, geometry, the committed data/."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.datagen import make_data
from pipeline.geometry.obstacle import OBSTACLE, obstacle_boxes
from pipeline.logs.reader import read_log
from pipeline.processing.preprocess import AlignParams, align
from pipeline.processing.segment import segment
from tests._data_helpers import REPO

DATA = REPO / "data"


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    a, b = tmp_path_factory.mktemp("a"), tmp_path_factory.mktemp("b")
    return a, make_data.make_all(a, lasa=["Angle"]), b, make_data.make_all(b, lasa=["Angle"])


def test_make_all_is_byte_for_byte_deterministic(made):
    a, pa, b, pb = made
    assert [p.relative_to(a) for p in pa] == [p.relative_to(b) for p in pb]
    assert len(pa) == 1 + 6 + 3 + 1
    for p, q in zip(pa, pb):
        assert p.read_bytes() == q.read_bytes(), p


def test_committed_data_is_what_make_all_writes(made):
    a, pa, _, _ = made
    if not DATA.is_dir():
        pytest.skip("data/ not generated")
    for p in pa:
        committed = DATA / p.relative_to(a)
        assert committed.is_file(), committed
        assert committed.read_bytes() == p.read_bytes(), (
            f"{committed} is stale: run python -m pipeline.datagen.make_data"
        )


def test_committed_data_is_complete_and_small():
    if not DATA.is_dir():
        pytest.skip("data/ not generated")
    assert len(list((DATA / "lasa").glob("*.mcap"))) == 30
    assert {p.stem for p in (DATA / "letters").glob("*.mcap")} == set(make_data.LETTERS) | {"A"}
    assert sorted(p.name for p in (DATA / "obstacle").glob("*.mcap")) == [
        f"blocks_{h}.mcap" for h in (1, 2, 3)
    ]
    assert sum(p.stat().st_size for p in DATA.rglob("*") if p.is_file()) < 10 * 2**20
    readme = (DATA / "README.md").read_text()
    assert "Khansari-Zadeh" in readme and "synthesised" in readme


def test_lasa_log_is_a_device_log(made):
    a, _, _, _ = made
    log = read_log(a / "lasa" / "Angle.mcap")
    assert len(log.button_t) == 14 and log.button_pressed.tolist() == [True, False] * 7
    assert np.all(np.abs(log.position[:, :2]) < 0.1)  # metres
    assert np.abs(log.position[:, 2]).max() < 0.011  # the writing plane, plus pen-up transits
    dt = np.diff(log.t)
    assert np.sum(dt == 0) == 2  # the duplicated stamps
    assert 1 <= np.sum(dt > 1.5 * np.median(dt)) <= 3  # the dropped samples
    _, strokes = make_data.lasa_demos("Angle")
    d = segment(log, min_samples=500)
    assert [len(x.t) for x in d] > [len(s.t) for s in strokes]


def test_json_example_reads_like_the_cdr_log(made):
    a, _, _, _ = made
    j = read_log(a / "json_example" / "lasa_Angle.mcap", button_field="grey")
    c = read_log(a / "lasa" / "Angle.mcap")
    assert_allclose(j.t, c.t, rtol=0, atol=1e-12)
    assert np.array_equal(j.position, c.position)
    assert_allclose(j.button_t, c.button_t, atol=1e-12)


def test_letters_share_start_and_goal(made):
    a, _, _, _ = made
    for letter in make_data.LETTERS:
        via = make_data.letter_path(letter)
        assert_allclose(via[0], make_data.LETTER_START, atol=1e-12)
        assert_allclose(via[-1], make_data.LETTER_GOAL, atol=1e-12)
        assert 0.03 <= np.ptp(via[:, 1]) <= 0.045  # ~3.5 cm tall (the end shift adds a little)
        log = read_log(a / "letters" / f"{letter}.mcap")
        ds = segment(log, min_samples=500)
        assert len(ds) == make_data.N_LETTER_DEMOS
        for d in ds:
            al = align(d, AlignParams())
            assert_allclose(al.x[0], make_data.LETTER_START, atol=1e-3)
            assert_allclose(al.x[-1], make_data.LETTER_GOAL, atol=1e-3)
            assert 1.0 < al.report["duration_s"] < 6.0
    assert 0.03 <= np.ptp(make_data.letter_path("A")[:, 1]) <= 0.04


def test_obstacle_demonstrations_clear_the_obstacle():
    for h in OBSTACLE.heights:
        log, truths = make_data.obstacle_log(h)
        top = OBSTACLE.top(h)
        assert obstacle_boxes(h)[-1].hi[2] == pytest.approx(top)
        assert len(segment(log, min_samples=500)) == make_data.N_OBSTACLE_DEMOS
        for tr in truths:
            x = tr.stroke.x
            assert_allclose(x[0], OBSTACLE.start, atol=1e-12)
            assert_allclose(x[-1], OBSTACLE.central_target, atol=1e-12)
            over = (x[:, 0] >= OBSTACLE.obstacle_x[0] - 0.002) & (x[:, 0] <= OBSTACLE.obstacle_x[1] + 0.002)
            clearance = x[over, 2] - top
            assert 0.007 < clearance.min() and clearance.max() < 0.014
            # never inside any box
            for box in obstacle_boxes(h):
                inside = np.all((x >= np.asarray(box.lo)) & (x <= np.asarray(box.hi)), axis=1)
                assert not inside.any()


def test_obstacle_geometry():
    assert OBSTACLE.top(1) == pytest.approx(0.022) and OBSTACLE.top(3) == pytest.approx(0.062)
    boxes = obstacle_boxes(2)
    assert [b.name for b in boxes] == ["cube_0", "cube_1", "lip"]
    assert_allclose(boxes[-1].half_extents * 2, [0.02, 0.08, 0.002])
    tg = OBSTACLE.targets()
    assert tg.shape == (9, 3)
    assert_allclose(tg[:, 1], np.arange(-0.08, 0.081, 0.02), atol=1e-12)
    assert_allclose(OBSTACLE.central_target, [0.12, 0, 0])
    with pytest.raises(ValueError):
        obstacle_boxes(0)
