"""The recording as a person reads it, checked structurally with rerun's own reader: one unit per sim
view, score bars named by method and case, the obstacle's boxes, every tab in the blueprint, and every
tab's content on the timeline the viewer opens on."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import rerun as rr
from omegaconf import OmegaConf

from pipeline.contracts import demos as demos_contract
from pipeline.contracts import runs, scores
from pipeline.datagen.touch_bag import write_touch_bag
from pipeline.logs.reader import read_log
from pipeline.processing.segment import segment
from pipeline.registry import BY_NAME
from pipeline.stages import ingest, simulate
from pipeline.stages import score as score_stage
from pipeline.stages.simulate import rerun_tab as sim_views
from pipeline.viz.recording import OPENING_TIMELINE, PEN_AXIS, PEN_FRAMES, decimated
from tests._rrd_helpers import blueprint as _blueprint
from tests._rrd_helpers import chunks as _chunks
from tests._rrd_helpers import views as _views

#: The quantity entities of a sim case (``/sim/<case>/<quantity>/<controller>``) and their view's unit.
UNITS = {"_rad": "(rad)", "_mm": "(mm)", "_Nm": "(N m)", "_N": "(N)"}


def _has(chunks: list, column: str) -> bool:
    return any(column in batch for _, _, batch in chunks)


@pytest.fixture(scope="module")
def recording(finished_run: Path) -> Path:
    return finished_run / "recording.rrd"


@pytest.mark.slow
def test_every_tab_exists_and_opens_on_time(recording: Path) -> None:
    from pipeline.registry import STAGES

    bp = _blueprint(recording)
    assert bp["/time_panel"]["TimePanelBlueprint:timeline"] == OPENING_TIMELINE
    names = [c.get("ContainerBlueprint:display_name") for c in bp.values()] + [v[1] for v in _views(bp)]
    for stage in STAGES:
        tab = stage.root.strip("/")
        assert any(n == tab or str(n).startswith(f"{tab}:") for n in names if n), f"no tab {tab}"
    # every entity with data over time is on the opening timeline (idmp's increments too)
    for entity, chunks in _chunks(recording).items():
        temporal = [tl for static, tl, _ in chunks if not static]
        if temporal and not entity.startswith("/__"):
            assert all(OPENING_TIMELINE in tl for tl in temporal), entity


@pytest.mark.slow
def test_no_sim_view_mixes_units(recording: Path) -> None:
    chunks = _chunks(recording)
    root, network_origin = f"{simulate.ROOT}/", sim_views.network_entity(simulate.ROOT)
    series = {e for e, c in chunks.items() if e.startswith(root) and _has(c, "Scalars:scalars")}
    assert series
    views = [(name, origin) for cls, name, origin in _views(_blueprint(recording)) if cls == "TimeSeries"]
    controllers = {c.value for c in runs.Controller}
    shown: set[str] = set()
    network = [(name, origin) for name, origin in views if origin == network_origin]
    if network:  # the network's size per executed trajectory: centres, one series per controller
        ((name, origin),) = network
        under = {e for e in series if e.startswith(origin + "/")}
        assert "(centres)" in name and under and {e.rsplit("/", 1)[1] for e in under} <= controllers
        shown |= under
    for name, origin in (v for v in views if v[1].startswith(root) and v[1] != network_origin):
        quantity = origin.rsplit("/", 1)[1]
        (unit,) = [u for s, u in UNITS.items() if quantity.endswith(s) and not quantity.endswith("_" + s)]
        assert unit in name, (name, origin)
        under = {e for e in series if e == origin or e.startswith(origin + "/")}
        assert under == {origin}, origin  # one entity: the quantity, one series per controller
        (names,) = [
            b["SeriesLines:names"][-1] for s, _, b in chunks[origin] if s and "SeriesLines:names" in b
        ]
        (rows,) = [b["Scalars:scalars"] for s, _, b in chunks[origin] if not s]
        assert all(len(row) == len(names) for row in rows), origin
        owners = {str(n).split(" ")[0] for n in names}
        assert owners <= controllers | {"envelope"} and owners & controllers, (origin, names)
        assert ("envelope" in owners) == quantity.startswith("joint"), (origin, names)
        shown |= under
    assert shown == series, "every sim series is in a view of its unit"


@pytest.mark.slow
def test_score_bars_carry_method_and_case(recording: Path, finished_run: Path) -> None:
    from pipeline.contracts.scores import CHARTED

    rows = scores.read(finished_run / "score" / scores.SCORES)
    value = {(r.metric, r.case, r.method): r.value for r in rows}
    chunks = _chunks(recording)
    bars = {e: c for e, c in chunks.items() if _has(c, "BarChart:values")}
    assert bars
    for entity, c in bars.items():
        _, score, charts, metric, case, method = entity.split("/")
        assert (score, charts) == ("score", "charts") and metric in CHARTED, entity
        assert all(static for static, _, _ in c), entity
        ((tensor,),) = [b["BarChart:values"][-1] for _, _, b in c]
        assert np.allclose(tensor["buffer"], [value[metric, case, method]]), entity
    expected = {(m, c, me) for (m, c, me) in value if m in CHARTED}
    assert {tuple(e.split("/")[3:]) for e in bars} == expected
    views = [(cls, origin) for cls, _, origin in _views(_blueprint(recording)) if cls == "BarChart"]
    assert sorted(o for _, o in views) == sorted(
        score_stage.chart_entity(m) for m in CHARTED if any(k[0] == m for k in value)
    )
    # the table is static, so it shows on every timeline
    assert all(static for static, _, _ in chunks[score_stage.table_entity()])


def _fake_sim_stage(stage_dir: Path, n_blocks: int | None) -> None:
    stage_dir.mkdir(parents=True)
    n = 500
    t = np.arange(n) * 1e-3
    x = np.column_stack([np.linspace(0, 0.12, n), np.zeros(n), 0.03 * np.sin(np.linspace(0, np.pi, n))])
    arrays = {name: np.zeros((n, 3)) for name in runs.RUN_ARRAYS}
    arrays.update(t=t, x_plan=x, x_cmd=x, x_exec=x + 1e-3, clearance=np.zeros((0, 2)))
    arrays.update(goal=x[-1], force_gain=np.array(1.0))
    flags = dict.fromkeys(runs.FLAGS, 0)
    entries = []
    for c in ("pd", "incremental_nn"):
        file = runs.run_file("blocks_2_t4", c)
        runs.save_run(stage_dir / file, arrays, {**flags, "completed": 1})
        entries.append(
            runs.RunEntry(
                case="blocks_2_t4",
                skill="blocks_2",
                controller=runs.Controller(c),
                file=file,
                scene="obstacle",
                n_blocks=n_blocks,
                target_index=4,
                goal=list(x[-1]),
                samples=n,
                completed=True,
                diverged=False,
                violated=False,
                collisions=0,
                centres=0,
                reused_from=None,
            )
        )
    runs.save_summary(stage_dir, ["pd", "incremental_nn"], entries)


def test_obstacle_boxes_and_tracking_error(tmp_path: Path) -> None:
    from pipeline.geometry.obstacle import OBSTACLE
    from pipeline.stages import simulate

    stage_dir = tmp_path / "simulate"
    _fake_sim_stage(stage_dir, n_blocks=2)
    cfg = BY_NAME["simulate"].config(OmegaConf.create({"sim": {"dt": 1e-3, "record_hz": 100}}))
    path = tmp_path / "rec.rrd"
    rec = rr.RecordingStream("test", recording_id="obstacle")
    rec.save(str(path), default_blueprint=rr.blueprint.Blueprint(simulate.views(stage_dir, cfg)))
    simulate.record(rec, stage_dir, cfg)
    rec.flush()
    rec.disconnect()
    chunks = _chunks(path)
    case = sim_views.case_entity(simulate.ROOT, "blocks_2_t4")
    (box,) = [b for s, _, b in chunks[f"{case}/obstacle"] if s]
    boxes = OBSTACLE.boxes(2)
    assert len(box["Boxes3D:centers"][-1]) == len(boxes) == 3  # two cubes and the lip
    assert np.allclose(box["Boxes3D:centers"][-1], [b.center for b in boxes])
    assert np.allclose(box["Boxes3D:half_sizes"][-1], [b.half_extents for b in boxes])
    # tracking error in mm, decimated to record_hz: 500 samples at 1 kHz -> 50, one series per controller
    (err,) = [b for s, _, b in chunks[f"{case}/tracking_error_mm"] if not s]
    assert len(err["Scalars:scalars"]) == 50 and all(len(row) == 2 for row in err["Scalars:scalars"])
    assert np.allclose(np.ravel(err["Scalars:scalars"]), np.sqrt(3) * 1.0)
    # the obstacle run is a 3-D scene: framed on the plan obliquely from above and in front, z up
    (eye,) = [c for k, c in _blueprint(path).items() if k.endswith("/EyeControls3D")]
    position, target = np.ravel(eye["EyeControls3D:position"]), np.ravel(eye["EyeControls3D:look_target"])
    plan = runs.load_view(stage_dir / runs.run_file("blocks_2_t4", "pd"), 10)["x_plan"]
    np.testing.assert_allclose(target, (plan.min(axis=0) + plan.max(axis=0)) / 2, atol=1e-6)
    assert position[2] > target[2] and position[1] < target[1] and not np.allclose(position[:2], target[:2])
    np.testing.assert_allclose(np.ravel(eye["EyeControls3D:eye_up"]), [0, 0, 1])


def test_plane_runs_are_seen_from_above(tmp_path: Path) -> None:
    from pipeline.stages import simulate

    stage_dir = tmp_path / "simulate"
    _fake_sim_stage(stage_dir, n_blocks=None)
    cfg = BY_NAME["simulate"].config(OmegaConf.create({"sim": {"dt": 1e-3, "record_hz": 100}}))
    path = tmp_path / "rec.rrd"
    rec = rr.RecordingStream("test", recording_id="plane")
    rec.save(str(path), default_blueprint=rr.blueprint.Blueprint(simulate.views(stage_dir, cfg)))
    simulate.record(rec, stage_dir, cfg)
    rec.disconnect()
    assert f"{sim_views.case_entity(simulate.ROOT, 'blocks_2_t4')}/obstacle" not in _chunks(path)
    (eye,) = [c for k, c in _blueprint(path).items() if k.endswith("/EyeControls3D")]
    position, target = np.ravel(eye["EyeControls3D:position"]), np.ravel(eye["EyeControls3D:look_target"])
    assert np.allclose(position[:2], target[:2]) and position[2] > target[2]


def test_every_controller_and_method_has_its_colour() -> None:
    from pipeline.contracts.rollouts import Method
    from pipeline.viz.recording import COLOURS, colour

    names = [c.value for c in runs.Controller] + [m.value for m in Method]
    assert set(names) <= set(COLOURS)
    assert len({COLOURS[n] for n in names}) == len(names), "one colour each"
    assert colour("dmp_plus_global") == COLOURS["dmp_plus"] and colour("idmp_random") == COLOURS["idmp"]


def test_decimated_keeps_ends_within_budget() -> None:
    from pipeline.viz.recording import MAX_POINTS, decimated

    for n in (1, 2, 200, MAX_POINTS, MAX_POINTS + 1, 2493, 10_000):
        idx = decimated(n)
        assert idx[0] == 0 and idx[-1] == n - 1 and len(idx) <= MAX_POINTS + 1
        assert np.all(np.diff(idx) > 0)
    assert len(decimated(MAX_POINTS - 1)) == MAX_POINTS - 1  # short trajectories are drawn whole


@pytest.mark.slow
def test_sim_quantities_are_downsampled_to_record_hz(finished_run: Path) -> None:
    """The recording half of test_simulate_stage's stage=all check, on the per-quantity entities: the
    recording's copy of each run (saved beside it at sim.record_hz, 50 Hz) is the full-rate run every
    20th step, and that is what is drawn."""
    path = finished_run / "simulate" / runs.run_file("Angle", runs.Controller.incremental_nn)
    run, view = runs.load_run(path), runs.load_view(path, 20)
    for k in runs.VIEW_ARRAYS:
        np.testing.assert_array_equal(view[k], run[k][::20])
    assert not any(k.startswith("view_") for k in run)  # load_run gives the run's own arrays
    T = len(run["t"])
    chunks = _chunks(finished_run / "recording.rrd")
    case = sim_views.case_entity(simulate.ROOT, "Angle")
    assert f"{case}/plan" in chunks and f"{case}/executed/incremental_nn" in chunks
    assert f"{case}/writing_plane" in chunks and f"{case}/task_frame" in chunks
    for q in (sim_views.joint_entity(0), sim_views.joint_entity(2), *sim_views.SERIES_UNITS):
        temporal = [(tl, b) for static, tl, b in chunks[f"{case}/{q}"] if not static]
        rows = sum(len(b["Scalars:scalars"]) for _, b in temporal)
        assert abs(rows - T / 20) <= 1, q  # downsampled 1 kHz -> 50 Hz
        assert {n for tl, _ in temporal for n in tl} == {"time"}, q
    (names,) = [b["SeriesLines:names"][-1] for s, _, b in chunks[f"{case}/{sim_views.joint_entity(0)}"] if s]
    assert "incremental_nn error" in names and names[-2:] == ["envelope lower bound", "envelope upper bound"]
    (e,) = [b for s, _, b in chunks[f"{case}/{sim_views.joint_entity(0)}"] if not s]
    column = names.index("incremental_nn error")
    np.testing.assert_allclose([row[column] for row in e["Scalars:scalars"]], run["e"][::20, 0])


def test_the_pens_orientation_is_drawn_as_its_frame(tmp_path: Path) -> None:
    """A recording with orientations (the Touch driver's bag): ingest draws the pen's frame along each
    demonstration, its three axes as arrows at each of a few points, x red, y green, z blue."""
    bag = write_touch_bag(tmp_path / "touch")
    demos = segment(read_log(bag, button_field="grey_button"), min_samples=20)
    stage_dir = tmp_path / "ingest"
    stage_dir.mkdir()
    demos_contract.save(stage_dir, [dataclasses.replace(d, source="touch") for d in demos])
    assert all(d.orientation is not None for d in demos_contract.load(stage_dir))
    rec = rr.RecordingStream("idmp-test", recording_id="pen")
    path = tmp_path / "pen.rrd"
    rec.save(path)
    ingest.record(rec, stage_dir, BY_NAME["ingest"].config(OmegaConf.create({})))
    rec.flush()
    chunks = _chunks(path)
    pens = sorted(e for e in chunks if e.endswith("/pen"))
    assert pens == [f"{ingest.demo_entity('touch', d.index)}/pen" for d in demos]
    (static, _, batch), *_ = chunks[pens[0]]
    assert static and "Arrows3D:vectors" in batch
    vectors = np.asarray(batch["Arrows3D:vectors"][0])
    assert vectors.shape == (3 * len(decimated(len(demos[0].t), PEN_FRAMES)), 3)
    np.testing.assert_allclose(np.linalg.norm(vectors, axis=1), PEN_AXIS, rtol=1e-6)


def test_score_charts_of_many_cases_draw_each_methods_mean() -> None:
    """Beyond CHART_CASES cases a chart holds one bar per method: its mean over the cases it has, the
    entity naming metric, the number of cases and the method; up to it, one bar per (case, method)."""
    from pipeline.stages.score import CHART_CASES, _bars

    rng = np.random.default_rng(3)
    cases = [f"shape{i}" for i in range(CHART_CASES + 1)]
    value = {(c, m, "mse_mm2"): float(rng.uniform()) for c in cases for m in ("dmp", "idmp")}
    del value[cases[0], "idmp", "mse_mm2"]
    bars = _bars(cases, ["dmp", "idmp"], value, "mse_mm2")
    assert [(e, m) for e, _, _, m in bars] == [
        (score_stage.chart_entity("mse_mm2", score_stage.mean_of(CHART_CASES + 1), "dmp"), "dmp"),
        (score_stage.chart_entity("mse_mm2", score_stage.mean_of(CHART_CASES), "idmp"), "idmp"),
    ]
    for _, _, v, m in bars:
        assert v == pytest.approx(np.mean([x for (c, me, _), x in value.items() if me == m]))
    few = _bars(cases[:3], ["dmp", "idmp"], value, "mse_mm2")
    assert [e.split("/")[4:] for e, _, _, _ in few] == [
        ["shape0", "dmp"],
        ["shape1", "dmp"],
        ["shape1", "idmp"],
        ["shape2", "dmp"],
        ["shape2", "idmp"],
    ]
    assert [x for _, x, _, _ in few] == [0.0, 2.0, 3.0, 5.0, 6.0]  # a gap between cases
