"""A test that looks: every tab of a run's recording, opened in rerun's web viewer under headless
Chromium (``pipeline.tools.viewer_screenshots``), shows something; and the check that says so fails on the
tabs of a recording without data.

Skipped where Debian's ``chromium`` or the Python package ``playwright`` is absent (``.ci/run``
installs the browser when it can).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
import rerun as rr
import rerun.blueprint as rrb
from PIL import Image

from pipeline.tools import viewer_screenshots
from pipeline.viz.recording import APP_ID
from tests.conftest import PY, REPO, env

MISSING = viewer_screenshots.missing()
#: Smaller than the documentation's figures (fewer pixels for the software rasteriser): seconds saved.
SIZE = (960, 600)

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(MISSING is not None, reason=f"no headless browser to look with: {MISSING}"),
]


def _shoot(rrd: Path, out: Path) -> tuple[subprocess.CompletedProcess, list[Path]]:
    """``python -m pipeline.tools.viewer_screenshots`` on ``rrd``, the way a user runs it."""
    args = [PY, "-m", "pipeline.tools.viewer_screenshots", str(rrd), "--out", str(out), "--prefix", "t"]
    proc = subprocess.run(
        [*args, "--size", f"{SIZE[0]}x{SIZE[1]}", "--timeout", "45"],
        cwd=REPO,
        env=env(),
        capture_output=True,
        text=True,
        timeout=240,
    )
    return proc, sorted(out.glob("t_*.png"), key=lambda p: p.stat().st_mtime_ns)


def test_every_tab_of_a_run_shows_data(finished_run: Path, tmp_path: Path) -> None:
    rrd = finished_run / "recording.rrd"
    proc, pngs = _shoot(rrd, tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    *_, tabs = viewer_screenshots.read_blueprint(rrd)
    # One tab per stage, each screenshotted, in the blueprint's order.
    assert [t.name for t in tabs] == ["ingest", "align", "dmp", "idmp", "sim", "score", "report"]
    assert [p.name for p in pngs] == [f"t_{t.name}.png" for t in tabs]
    for png in pngs:
        assert Image.open(png).size == SIZE
        assert viewer_screenshots.blank_reason(png) is None


def test_the_check_fails_on_tabs_without_data(tmp_path: Path) -> None:
    """The same views as a run's (3-D paths, time series), over entities that hold nothing."""
    rec = rr.RecordingStream(APP_ID, recording_id="empty")
    series = [rrb.TimeSeriesView(origin=f"/sim/{j}", name=f"joint {j}") for j in range(3)]
    blueprint = rrb.Blueprint(
        rrb.Tabs(rrb.Spatial3DView(origin="/ingest", name="ingest"), rrb.Grid(*series, name="sim")),
        rrb.TimePanel(timeline="time"),
    )
    rec.save(str(tmp_path / "empty.rrd"), default_blueprint=blueprint)
    rec.set_time("time", duration=0.0)
    rec.log("/elsewhere", rr.Points3D([[0.0, 0.0, 0.0]]))  # a timeline, nothing in the views
    rec.flush()
    rec.disconnect()
    proc, pngs = _shoot(tmp_path / "empty.rrd", tmp_path)
    assert [p.name for p in pngs] == ["t_ingest.png", "t_sim.png"]
    assert proc.returncode == 1, proc.stdout + proc.stderr  # the command says so too
    for png in pngs:
        assert viewer_screenshots.blank_reason(png) is not None
