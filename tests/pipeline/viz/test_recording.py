"""The rerun recording: read back with rerun's own reader, entity tree and lengths as designed,
complete after partial calls, and equal (by `rerun rrd compare`) for two runs of one config."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
import rerun.chunk as rrc

from pipeline.runtime import artifacts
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


def _roots(summary: dict) -> set[str]:
    return {e.split("/")[1] for e in summary if not e.startswith("/__")}


def test_entities_and_lengths(finished_run: Path) -> None:
    path = finished_run / "recording.rrd"
    (store,) = rrc.RrdReader(path).recordings()
    assert store.application_id == APP_ID and store.recording_id == str(finished_run)
    assert rrc.RrdReader(path).blueprints(), "the default blueprint is saved with the recording"
    names = [
        v
        for c in rrc.RrdReader(path).stream().collect().stream()
        if c.entity_path == "/__properties"
        for k, v in c.to_record_batch().to_pydict().items()
        if k == "RecordingInfo:name"
    ]
    # named after the run, not listed by its start time in the viewer
    assert names == [[[f"quick {finished_run.name}"]]], names
    s = _summary(path)
    from pipeline.registry import STAGES

    assert _roots(s) == {st.root.strip("/") for st in STAGES}
    assert {"ingest", "align", "dmp", "idmp", "sim", "score"} <= _roots(s)

    raw = {
        (d["source"], int(d["index"])): len(d["t"])
        for d in artifacts.load_records(finished_run / "ingest" / "demos.npz")
    }
    # drawn with at most MAX_POINTS samples (the artifacts keep every one)
    drawn = len(decimated(raw["Angle", 0]))
    assert s["/ingest/Angle/0"][0] == drawn and s["/ingest/Angle/0"][2] == ("time",)
    assert s["/ingest/Angle/0/path"][:2] == (1, True)
    aligned = len(decimated(200))  # the small config resamples to 200 samples
    assert s["/align/Angle/0"][0] == aligned
    for method in ("dmp", "dmp_plus"):
        assert s[f"/dmp/Angle/{method}"][0] == aligned + 1  # and the method's colour, static
    # idmp: the rollout of every transition state m = 0..3 and the error per increment
    # (also on `time`, increment m at m s, so the tab shows them on the timeline the viewer opens on)
    assert s["/idmp/Angle/rollout"][0] == 4 + 1 and s["/idmp/Angle/rollout"][2] == ("increment", "time")
    assert s["/idmp/errors/A/error"][0] == 4 + 1 and s["/idmp/errors/A/error"][2] == ("increment", "time")
    # sim: one entity per quantity (a series per controller), the obstacle-free plan static
    assert s["/sim/Angle/plan"][1] and s["/sim/Angle/tracking_error_mm"][2] == ("time",)
    assert s["/idmp/errors_log10/A/error"][2] == ("increment", "time")
    # the task frame's axes beside the paths of every 3-D view (one per source or case)
    for root in ("/ingest", "/align", "/dmp", "/idmp", "/sim"):
        assert s[f"{root}/Angle/task_frame"][1], root
    assert s["/score/charts/mse_mm2/Angle/idmp"][:2] == (1, True)
    assert s["/score/tables/mse_mm2"][:2] == (1, True) and s["/score/table"][:2] == (1, True)
    assert not any("fit_s" in e for e in s)  # wall-clock values stay out of the recording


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
