"""``sim.cases`` that match nothing: a WARNING in the log and in the report, naming the cases there are."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest

from pipeline.contracts import runs
from pipeline.contracts.plan import Kind
from pipeline.contracts.report import REPORT
from pipeline.report import simulation
from pipeline.stages.simulate import Trajectory, select_cases
from tests.conftest import InProcess

T = np.linspace(0.0, 1.0, 5)
X = np.zeros((5, 3))


def _traj(case: str, skill: str | None = None) -> Trajectory:
    return Trajectory(case, skill or case, T, X, X[-1], None)


def test_select_cases_keeps_order_and_warns_about_unmatched_names() -> None:
    trajs = [_traj("Angle"), _traj("Sshape"), _traj("A")]
    assert select_cases(trajs, None) == (trajs, []) and select_cases(trajs, []) == (trajs, [])
    assert select_cases(trajs, ["A", "Angle"]) == ([trajs[0], trajs[2]], [])
    kept, (warning,) = select_cases(trajs, ["Angle", "Nope"])
    assert kept == [trajs[0]]
    assert warning == "sim.cases names ['Nope'], which match no case of this experiment (Angle, Sshape, A)"
    kept, (warning,) = select_cases(trajs, ["Nope"])
    assert kept == []
    assert warning.startswith("sim.cases = [Nope] matches none of this experiment's cases (Angle, Sshape, A)")
    assert "nothing was simulated" in warning


def test_target_cases_match_and_are_mentioned() -> None:
    trajs = [_traj(f"blocks_2_t{k}", "blocks_2") for k in range(3)]
    assert select_cases(trajs, ["blocks_2_t1"])[0] == [trajs[1]]
    assert select_cases(trajs, ["blocks_2"])[0] == trajs
    (warning,) = select_cases(trajs, ["blocks_9"])[1]
    assert "(blocks_2 (each also as <case>_t<k>, k = 0..8))" in warning


def test_the_summary_carries_the_warnings_only_when_there_are_some(tmp_path: Path) -> None:
    runs.save_summary(tmp_path, ["pd"], [])
    assert "warnings" not in (tmp_path / runs.SUMMARY).read_text()
    assert runs.load_warnings(tmp_path) == [] and simulation.load_warnings(tmp_path) == []
    runs.save_summary(tmp_path, ["pd"], [], ["nothing matched"])
    assert simulation.load_warnings(tmp_path) == ["nothing matched"]
    assert simulation.load_warnings(None) == [] and simulation.load_warnings(tmp_path / "absent") == []
    text = simulation.section(Kind.self, [], [], ["nothing matched"])
    assert "> **WARNING** (simulate): nothing matched" in text and "No simulation rows" in text


@pytest.mark.slow
def test_a_run_whose_sim_cases_match_nothing_says_so(
    inprocess: InProcess, caplog: pytest.LogCaptureFixture
) -> None:
    with caplog.at_level(logging.WARNING, logger="pipeline.stages.simulate"):
        run_dir = inprocess("nope", "sim.cases=[Nope]", "record=false")
    warnings = [r for r in caplog.records if r.levelno == logging.WARNING and r.name.endswith("simulate")]
    assert len(warnings) == 1
    message = warnings[0].getMessage()
    assert "sim.cases = [Nope] matches none of this experiment's cases (A, Angle)" in message
    report = (run_dir / "report" / REPORT).read_text()
    assert report.count("> **WARNING** (simulate): sim.cases = [Nope] matches none") == 2  # header, section
    assert runs.load_summary(run_dir / "simulate")[1] == []
