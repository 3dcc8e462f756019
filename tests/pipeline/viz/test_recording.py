"""The rerun recording: read back with rerun's own reader, entity tree and lengths as designed,
complete after partial calls, and equal (by `rerun rrd compare`) for two runs of one config."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
import rerun.chunk as rrc

from pipeline.contracts import demos as demos_contract
from pipeline.registry import STAGES
from pipeline.runtime import artifacts
from pipeline.stages import align, fit_dmp, grow_idmp, ingest, score, simulate
from pipeline.stages.simulate import rerun_tab
from pipeline.viz.recording import APP_ID, decimated
from tests.conftest import InProcess, Pipeline, env

pytestmark = pytest.mark.slow


def _summary(path: Path) -> dict[str, tuple[int, bool, tuple[str, ...]]]:
    """entity -> (rows, static, timelines) of every chunk (rows summed over chunks)."""
    out: dict[str, tuple[int, bool, tuple[str, ...]]] = {}
    for chunk in rrc.RrdReader(path).stream().collect().stream():
        rows, _, timelines = out.get(chunk.entity_path, (0, chunk.is_static, ()))
        out[chunk.entity_path] = (
            rows + chunk.num_rows,
            chunk.is_static,
            tuple(sorted(set(timelines) | set(chunk.timeline_names))),
        )
    return out


#: Samples of an aligned demonstration as drawn: the small config resamples to 200.
ALIGNED = len(decimated(200))


def _roots(summary: dict) -> set[str]:
    return {e.split("/")[1] for e in summary if not e.startswith("/__")}


@pytest.fixture(scope="module")
def summary(finished_run: Path) -> dict[str, tuple[int, bool, tuple[str, ...]]]:
    return _summary(finished_run / "recording.rrd")


def test_the_recording_is_the_runs_with_its_blueprint(finished_run: Path) -> None:
    path = finished_run / "recording.rrd"
    (store,) = rrc.RrdReader(path).recordings()
    assert store.application_id == APP_ID and store.recording_id == str(finished_run)
    assert rrc.RrdReader(path).blueprints(), "the default blueprint is saved with the recording"


def test_the_recording_is_named_after_the_run(finished_run: Path) -> None:
    """Not listed by its start time in the viewer."""
    names = [
        v
        for c in rrc.RrdReader(finished_run / "recording.rrd").stream().collect().stream()
        if c.entity_path == "/__properties"
        for k, v in c.to_record_batch().to_pydict().items()
        if k == "RecordingInfo:name"
    ]
    assert names == [[[f"quick {finished_run.name}"]]], names


def test_one_entity_root_per_stage(summary: dict) -> None:
    assert _roots(summary) == {st.root.strip("/") for st in STAGES}


def test_demonstrations_are_drawn_decimated_on_time(summary: dict, finished_run: Path) -> None:
    raw = {
        (d["source"], int(d["index"])): len(d["t"])
        for d in artifacts.load_records(finished_run / "ingest" / demos_contract.DEMOS)
    }
    raw_demo = ingest.demo_entity("Angle", 0)
    # drawn with at most MAX_POINTS samples (the artifacts keep every one)
    assert summary[raw_demo][0] == len(decimated(raw["Angle", 0])) and summary[raw_demo][2] == ("time",)
    assert summary[f"{raw_demo}/path"][:2] == (1, True)
    assert summary[align.aligned_entity("Angle/0")][0] == ALIGNED


def test_each_baseline_is_drawn_with_its_colour(summary: dict) -> None:
    for method in ("dmp", "dmp_plus"):
        assert summary[fit_dmp.model_entity("Angle", method)][0] == ALIGNED + 1  # + the colour, static


def test_idmp_draws_every_transition_state_and_its_error(summary: dict) -> None:
    """The rollout of every transition state m = 0..3 and the error per increment, also on ``time``
    (increment m at m s, so the tab shows them on the timeline the viewer opens on)."""
    rollout = f"{grow_idmp.case_entity('Angle')}/rollout"
    for entity in (rollout, grow_idmp.error_entity("A")):
        assert summary[entity][0] == 4 + 1 and summary[entity][2] == ("increment", "time"), entity
    assert summary[grow_idmp.error_entity("A", log10=True)][2] == ("increment", "time")


def test_sim_draws_the_plan_and_one_entity_per_quantity(summary: dict) -> None:
    case = rerun_tab.case_entity(simulate.ROOT, "Angle")
    assert summary[f"{case}/plan"][1] and summary[f"{case}/tracking_error_mm"][2] == ("time",)


def test_every_3d_view_has_the_task_frame(summary: dict) -> None:
    """The task frame's axes beside the paths of every 3-D view (one per source or case)."""
    for root in (ingest.ROOT, align.ROOT, fit_dmp.ROOT, grow_idmp.ROOT, simulate.ROOT):
        assert summary[f"{root}/Angle/task_frame"][1], root


def test_scores_are_drawn_as_charts_and_tables(summary: dict) -> None:
    assert summary[score.chart_entity("mse_mm2", "Angle", "idmp")][:2] == (1, True)
    assert summary[score.table_entity("mse_mm2")][:2] == (1, True)
    assert summary[score.table_entity()][:2] == (1, True)


def test_wall_clock_values_stay_out_of_the_recording(summary: dict) -> None:
    assert not any("fit_s" in e for e in summary)


def test_recording_is_complete_after_each_partial_call(inprocess: InProcess) -> None:
    run_dir = inprocess("default", "stage=[ingest,align]")
    assert _roots(_summary(run_dir / "recording.rrd")) == {"ingest", "align"}
    inprocess("default", "stage=fit_dmp")
    assert _roots(_summary(run_dir / "recording.rrd")) == {"ingest", "align", "dmp"}


@pytest.mark.skipif(
    shutil.which("rerun") is None and not (Path(__import__("sys").executable).parent / "rerun").exists(),
    reason="no rerun CLI",
)
def test_two_runs_give_equal_recordings(finished_run: Path, pipeline: Pipeline) -> None:
    pipeline("stage=all")
    (again,) = pipeline.run_dirs()
    cli = shutil.which("rerun") or str(Path(__import__("sys").executable).parent / "rerun")
    proc = subprocess.run(
        [
            cli,
            "rrd",
            "compare",
            "--unordered",
            str(finished_run / "recording.rrd"),
            str(again / "recording.rrd"),
        ],
        capture_output=True,
        text=True,
        env=env(),
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
