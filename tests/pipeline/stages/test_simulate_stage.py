"""Stage ``simulate`` in the pipeline: artifacts and recording of a small ``stage=all``, weight reuse
from one skill to the next, a too-tight envelope recorded as a violation, an unreachable plan refused
before any simulation, and scores that are the same bytes for the same config."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import rerun.chunk as rrc

from pipeline.contracts import runs
from pipeline.sim.scoring import contact_force_error, run_metrics
from pipeline.stages import simulate
from pipeline.stages.simulate import rerun_tab as sim_views
from pipeline.stages.simulate.rerun_tab import SERIES_UNITS, joint_entity
from tests.conftest import InProcess, Pipeline

pytestmark = pytest.mark.slow


def _rows(run_dir: Path) -> list[dict[str, str]]:
    with open(run_dir / "scores.csv", newline="") as f:
        return list(csv.DictReader(f))


def _value(rows: list[dict[str, str]], case: str, method: str, metric: str) -> float:
    (v,) = [
        float(r["value"]) for r in rows if (r["case"], r["method"], r["metric"]) == (case, method, metric)
    ]
    return v


def test_stage_all_writes_the_runs_and_records_them(finished_run: Path) -> None:
    sim = finished_run / "simulate"
    summary = json.loads((sim / "summary.json").read_text())
    assert summary["methods"] == ["pd", "incremental_nn"]
    assert [(r["case"], r["controller"]) for r in summary["runs"]] == [
        ("Angle", "pd"),
        ("Angle", "incremental_nn"),
    ]
    run = runs.load_run(sim / "Angle__incremental_nn.npz")
    assert {*runs.RUN_ARRAYS, "flags"} <= set(run)
    T = len(run["t"])
    assert T > 1000 and np.allclose(np.diff(run["t"]), 1e-3)  # 1 kHz
    for k in ("x_plan", "x_exec", "q_d", "q", "e", "lower", "upper", "tau", "contact_force"):
        assert run[k].shape == (T, 3) and np.isfinite(run[k]).all(), k
    assert run["completed"] == 1 and run["diverged"] == 0
    assert np.linalg.norm(run["contact_force"], axis=1).max() > 0  # the pen writes on the plane
    assert (sim / "networks" / "incremental_nn.npz").exists()

    chunks = list(rrc.RrdReader(finished_run / "recording.rrd").stream().collect().stream())
    rows = {}
    for c in chunks:
        rows[c.entity_path] = rows.get(c.entity_path, 0) + c.num_rows
    case = sim_views.case_entity(simulate.ROOT, "Angle")
    assert f"{case}/plan" in rows and f"{case}/executed/incremental_nn" in rows
    for entity in (f"{case}/{q}" for q in (joint_entity(0), joint_entity(2), *SERIES_UNITS)):
        assert abs(rows[entity] - 1 - T / 20) <= 1, entity  # downsampled 1 kHz -> 50 Hz (+ static names)
    entity = f"{case}/{joint_entity(0)}"
    timelines = {n for c in chunks if c.entity_path == entity for n in c.timeline_names}
    assert timelines == {"time"}


def test_weights_are_carried_and_scores_are_reproducible(inprocess: InProcess) -> None:
    overrides = ("sim.cases=null", "controller.methods=[incremental_nn,incremental_nn_scratch]")
    run_dir = inprocess("reuse", "stage=all", *overrides)
    summary = json.loads((run_dir / "simulate" / "summary.json").read_text())["runs"]
    reuse = [r for r in summary if r["controller"] == "incremental_nn"]
    assert (
        [r["case"] for r in reuse] == ["A", "Angle"]
        and reuse[1]["reused_from"] == "A"
        and reuse[0]["reused_from"] is None
    )
    scratch = {r["case"]: r["centres"] for r in summary if r["controller"] == "incremental_nn_scratch"}
    assert reuse[1]["centres"] > scratch["Angle"]  # W = [W_ori | W_ex]: A's centres kept
    first = [
        runs.load_run(run_dir / "simulate" / f"A__{m}.npz")["q"]
        for m in ("incremental_nn", "incremental_nn_scratch")
    ]
    assert np.array_equal(*first)  # nothing to reuse on the first skill: the same run
    rows = _rows(run_dir)
    assert all(math.isfinite(float(r["value"])) for r in rows)
    before = (run_dir / "scores.csv").read_bytes()
    inprocess("reuse", "stage=[simulate,score]", *overrides)
    assert (run_dir / "scores.csv").read_bytes() == before


def test_too_tight_envelope_is_recorded_as_a_violation(
    inprocess: InProcess, caplog: pytest.LogCaptureFixture
) -> None:
    with caplog.at_level("INFO"):
        run_dir = inprocess(
            "tight", "stage=all", "controller.envelope.v0=1e-4", "controller.envelope.vinf=1e-5"
        )
    rows = _rows(run_dir)
    for method in ("pd", "incremental_nn"):
        assert _value(rows, "Angle", method, "envelope_violations") >= 1
        assert _value(rows, "Angle", method, "violation_s") > 0.1
        assert _value(rows, "Angle", method, "envelope_max_frac") > 1
        assert _value(rows, "Angle", method, "completed") == 1.0  # ended cleanly, not diverged
    assert all(math.isfinite(float(r["value"])) for r in rows)
    summary = json.loads((run_dir / "simulate" / "summary.json").read_text())["runs"]
    assert all(r["violated"] and not r["diverged"] for r in summary)
    # where a user sees it: a count in metrics.json, and the run log's last line, a warning
    metrics = json.loads((run_dir / "metrics.json").read_text())
    counts = [_value(rows, "Angle", m, "envelope_violations") for m in ("pd", "incremental_nn")]
    assert metrics["envelope_violations"] == sum(counts) >= 2 and metrics["runs_outside_envelope"] == 2
    last = caplog.records[-1]
    assert last.levelname == "WARNING" and last.getMessage().startswith(f"summary: report {run_dir}")
    assert "2 of 2 runs left their envelope: pd on case 'Angle' (" in last.getMessage()
    assert "incremental_nn on case 'Angle'" in last.getMessage() and "x the bound)" in last.getMessage()


def test_unreachable_plan_is_a_clean_error_before_any_simulation(pipeline: Pipeline) -> None:
    proc = pipeline("sim.placement.scale=10", check=False)
    assert proc.returncode == 2
    assert "case 'Angle'" in proc.stderr and "plan sample 0" in proc.stderr
    assert "outside the arm's reachable workspace" in proc.stderr and "Traceback" not in proc.stderr
    (run_dir,) = pipeline.run_dirs()
    assert not list((run_dir / "simulate").glob("*.npz"))


def test_unknown_controller_is_refused_at_composition(pipeline: Pipeline) -> None:
    proc = pipeline("stage=all", "controller.methods=[pid]", check=False)
    assert (
        proc.returncode != 0
        and "pid" in proc.stderr
        and "incremental_nn" in proc.stderr
        and "Traceback" not in proc.stderr
    )
    assert not pipeline.run_dirs()  # nothing ran


def test_run_metrics_on_a_synthetic_run() -> None:
    T = 2001
    t = np.arange(T) * 1e-3
    x = np.zeros((T, 3))
    x[:, 0] = np.linspace(0, 0.1, T)
    e = np.zeros((T, 3))
    e[1000:1100, 1] = 0.02  # outside a 0.01 rad envelope for 0.1 s
    force = np.zeros((T, 3))
    force[:, 2] = 1.0
    run = {
        "t": t,
        "x_plan": x,
        "x_cmd": x,
        "x_exec": x + [0.0, 0.001, 0.0],
        "e": e,
        "lower": np.full((T, 3), -0.01),
        "upper": np.full((T, 3), 0.01),
        "contact_force": force,
        "clearance": np.array([[0.0, 0.01], [1.0, 0.004]]),
        "goal": x[-1],
        "force_gain": 0.8,
        "completed": 1,
        "collisions": 0,
        "has_obstacle": 1,
    }
    m = run_metrics(run)
    assert m["rmse_m"] == pytest.approx(0.001) and m["goal_error_m"] == pytest.approx(0.001)
    assert m["envelope_violations"] == 1 and m["violation_s"] == pytest.approx(0.1)
    assert m["joint_max_rad"] == pytest.approx(0.02) and m["envelope_max_frac"] == pytest.approx(2.0)
    assert m["min_clearance_m"] == 0.004 and m["completed"] == 1.0
    err, mean = contact_force_error(force, 0.8)
    assert mean == pytest.approx(1.0) and err == pytest.approx(np.sqrt((1.0 + (T - 1) * 0.04) / T))
