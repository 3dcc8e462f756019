"""The report about one's own skill (``exp.report=skill``: pipeline.report.own_skill, its records
pipeline.report.skill_records, its verdict pipeline.report.advice): the verdict first, poor figures with
the config keys to change, every envelope violation in the first lines, the skill's figure; and the
paper's experiments' reports as they were."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from idmp import StopCriterion
from pipeline.contracts import scores
from pipeline.contracts.rollouts import Method, Rollout
from pipeline.contracts.runs import Controller, RunEntry
from pipeline.geometry.scene_kind import SceneKind
from pipeline.registry import BY_NAME
from pipeline.report import advice, skill_records
from pipeline.report.advice import BOUNDS
from pipeline.report.skill_records import Execution, Fit, Growth, SkillCase
from tests.conftest import PY, REPO, env

#: How many lines of report.md count as its first: the header (up to ~7 lines) and the verdict block.
FIRST_LINES = 30


# -- unit tests on small synthetic records ------------------------------------------------------------
T = np.linspace(0.0, 2.0, 201)
PATH = np.column_stack([0.05 * T, 0.02 * np.sin(3 * T), 0.001 * T])


def _rollout(y: np.ndarray, label: str = "idmp", case: str = "pen") -> Rollout:
    return Rollout(
        case=case, method=Method(label), label=label, t=T, y=y, target=PATH, fit_s=0.0, n_params=10
    )


def _case(rms_mm: float, max_mm: float, n: int, cap: int, session: int, tol: float | None) -> SkillCase:
    """A skill of ``n`` kernels grown ``session`` of at most ``cap`` increments, fitting as given."""
    fit = Fit(
        model="IDMP",
        rms_mm=rms_mm,
        max_mm=max_mm,
        worst_s=1.0,
        worst_frac=0.5,
        n_kernels=n,
        increments=session,
        n_params=2 * n + session,
    )
    growth = Growth(
        total=session, session=session, cap=cap, criterion=StopCriterion.rms, tol=tol, final=rms_mm / 1e3
    )
    return SkillCase(case="pen", demo="pen/0", skill=_rollout(PATH), dmp=None, idmp=fit, growth=growth)


def _report_cfg(**sections: dict):
    return BY_NAME["report"].config(OmegaConf.create(sections))


def _run(controller: str, pen_bound: float | None = None, **metrics: float) -> Execution:
    entry = RunEntry(
        case="pen",
        skill="pen",
        controller=Controller(controller),
        file="pen.npz",
        scene=SceneKind.plane,
        n_blocks=None,
        target_index=None,
        goal=[0.0, 0.0, 0.0],
        samples=10,
        completed=True,
        diverged=False,
        violated=metrics.get("envelope_violations", 0) > 0,
        collisions=0,
        centres=0,
        reused_from=None,
        pen_bound=pen_bound,
    )
    base = {"rmse_m": 5e-5, "plan_rmse_m": 5e-5, "envelope_violations": 0.0, "completed": 1.0}
    return Execution(entry=entry, metrics={**base, **metrics}, outside=(0.2, 0.4) if metrics else None)


def test_worst_point_is_the_time_and_the_share_of_the_path_where_the_fit_is_furthest() -> None:
    y = PATH.copy()
    y[150] += [0.0, 0.003, 0.0]  # 3 mm off at t = 1.5 s
    t, share, dist = skill_records.worst_point(T, y, PATH)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(PATH, axis=0), axis=1))])
    assert t == pytest.approx(1.5) and dist == pytest.approx(3.0)
    assert share == pytest.approx(arc[150] / arc[-1]) and 0.5 < share < 1.0


def test_the_executed_path_is_moved_into_the_demonstrations_frame_and_matched_to_its_plan() -> None:
    anchor = np.array([0.1, -0.2, 0.05])  # the sim's task frame: the plan moved by a constant
    t_sim = np.arange(0.0, 2 * T[-1] + 1e-9, 1e-3)  # executed twice as slowly as planned
    plan = np.column_stack([np.interp(t_sim / 2, T, PATH[:, k]) for k in range(3)]) - anchor
    run = {"t": t_sim, "x_plan": plan, "x_exec": plan + 1e-4}
    other = _rollout(PATH * 1.5, label="dmp")
    path = skill_records.executed_path(run, 2.0, [other, _rollout(PATH)])
    assert path is not None and path.plan == "idmp" and path.mismatch_mm < 0.01
    np.testing.assert_allclose(path.x, plan + 1e-4 + anchor, atol=1e-6)  # x_exec + (y[0] - x_plan[0])
    np.testing.assert_allclose(path.t, t_sim / 2)  # back on the demonstration's clock
    assert skill_records.executed_path(run, 2.0, [other]) is None  # not its plan: not drawn


def test_a_good_fit_needs_no_change_and_a_small_model_names_its_keys() -> None:
    cfg = _report_cfg(dmp={"n_kernels": 5}, idmp={"max_increments": 0})
    assert advice.fit_advice(_case(0.2, 0.8, 20, 20, 3, 2.5e-4), cfg) == []
    small = advice.fit_advice(_case(1.7, 3.9, 5, 0, 0, 2.5e-4), cfg)
    assert all(line.startswith("  - **What to change:** ") for line in small)
    text = "\n".join(small)
    assert "`idmp.max_increments`" in text and "`dmp.n_kernels=auto`" in text and "raise" in text
    # growth that reached a loose tolerance: lower idmp.tol, not more kernels
    loose = advice.fit_advice(_case(0.9, 1.5, 40, 40, 2, 1e-3), _report_cfg())
    assert any("lower `idmp.tol`" in line for line in loose)
    assert not any("dmp.n_kernels" in line or "max_increments" in line for line in loose)


def test_runs_outside_their_envelope_get_the_controllers_keys() -> None:
    cfg = _report_cfg()
    assert advice.run_advice(_run("incremental_nn"), cfg) == []
    nn = advice.run_advice(_run("incremental_nn", envelope_violations=2.0, envelope_max_frac=1.5), cfg)
    assert any("`controller.envelope.v0`" in line for line in nn)  # outside during the learning transient
    pd = _run("pd", envelope_violations=1.0, envelope_max_frac=3.0, rmse_m=3e-3)
    text = "\n".join(advice.run_advice(pd, cfg))
    assert "`controller.pd.kp`" in text and "incremental_nn" in text and "`controller.envelope.vinf`" in text
    line = advice.run_line(pd, named=False)
    assert "**left its envelope**" in line and "1 violation(s)" in line and "3 × the bound" in line
    assert f"bound {BOUNDS.tracking_rmse_mm:g} mm" in line and "pen within" not in line


def test_an_envelope_fitted_to_a_pen_bound_is_stated_at_the_pen_and_widened_by_raising_the_bound() -> None:
    cfg = _report_cfg(controller={"pen_bound": 3e-3})
    good = advice.run_line(_run("incremental_nn", pen_bound=3e-3), named=False)
    assert "inside its envelope (pen within 3 mm of the plan)" in good
    pd = _run("pd", pen_bound=3e-3, envelope_violations=1.0, envelope_max_frac=2.0, rmse_m=3e-3)
    assert "**left its envelope** (inside it: pen within 3 mm of the plan)" in advice.run_line(
        pd, named=False
    )
    text = "\n".join(advice.run_advice(pd, cfg))
    # vinf is fitted to the bound: widen the envelope by the bound, 20 % above what the peak needed
    assert "raise `controller.pen_bound` (now 3 mm) to about 0.0072 (7.2 mm)" in text
    assert "raise `controller.envelope.vinf`" not in text


# -- end to end: python -m pipeline experiment=own on a committed log ------------------------------------


def _own(run_dir: Path, data_root: Path, *overrides: str) -> Path:
    """``python -m pipeline experiment=own`` on LASA's Angle (one case, 2.5 s: seconds), as a user runs it."""
    args = [
        PY,
        "-m",
        "pipeline",
        "experiment=own",
        f"data.files=[{data_root}/lasa/Angle.mcap]",
        "progress=false",
        "record=false",
        f"hydra.run.dir={run_dir}",
        *overrides,
    ]
    proc = subprocess.run(args, cwd=REPO, env=env(), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return run_dir


@pytest.fixture(scope="module")
def own_run(tmp_path_factory: pytest.TempPathFactory, data_root: Path) -> Path:
    return _own(tmp_path_factory.mktemp("own") / "run", data_root)


@pytest.fixture(scope="module")
def too_small_run(tmp_path_factory: pytest.TempPathFactory, data_root: Path) -> Path:
    """A model too small for the demonstration, executed in an envelope far too tight for any controller."""
    overrides = ["dmp.n_kernels=5", "idmp.max_increments=0"]
    overrides += ["controller.envelope.vinf=0.0005", "controller.envelope.v0=0.0005"]
    return _own(tmp_path_factory.mktemp("own_small") / "run", data_root, *overrides)


def _verdict(report: str) -> list[str]:
    lines = report.splitlines()
    start, end = lines.index("## Verdict"), lines.index("## Fit")
    return lines[start + 1 : end]


@pytest.mark.slow
def test_the_skill_report_opens_with_the_verdict_and_drops_the_papers_claims(own_run: Path) -> None:
    report = (own_run / "report.md").read_text(encoding="utf-8")
    lines = report.splitlines()
    assert lines[0] == "# Skill report: experiment `own` (self)"
    assert "## Verdict" in lines[:FIRST_LINES] and lines.index("## Verdict") < 10
    assert "The paper's ordering" not in report and "IDMP < DMP+ < DMP" not in report
    verdict = _verdict(report)
    (fit,) = [v for v in verdict if v.startswith("- Fit")]
    # the numbers are scores.csv's
    value = {(s.method, s.metric): s.value for s in scores.read(own_run / "scores.csv")}
    assert (
        f"RMS {value['idmp', 'rmse_m'] * 1e3:.3g} mm" in fit
        and f"max {value['idmp', 'max_dev_mm']:.3g} mm" in fit
    )
    assert f"(bounds {BOUNDS.fit_rms_mm:g} / {BOUNDS.fit_max_mm:g} mm)" in fit and "along the path" in fit
    assert any(v.startswith("- Growth") and "increments" in v for v in verdict)
    for controller in ("pd", "incremental_nn"):
        (run,) = [v for v in verdict if v.startswith(f"- Execution (`{controller}`)")]
        assert f"tracking RMSE {value[controller, 'rmse_m'] * 1e3:.3g} mm" in run
        assert ("**left its envelope**" in run) == (value[controller, "envelope_violations"] > 0)
    # the sections that follow are kept
    for heading in ("## Fit", "## Execution", "## Growth of the skill", "## Simulation", "## Scores"):
        assert any(line.startswith(heading) for line in lines), heading
    assert "## Configuration" in lines and "report: skill" in report


@pytest.mark.slow
def test_the_skill_figure_is_a_png_linked_from_the_report(own_run: Path) -> None:
    import matplotlib.image as mpimg

    report = (own_run / "report.md").read_text(encoding="utf-8")
    assert "![Angle](report/skill_Angle.png)" in report
    png = own_run / "report" / "skill_Angle.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(png)
    assert img.shape[0] > 200 and img.shape[1] > 400 and float(np.ptp(img[..., :3])) > 0.1
    # both controllers' paths were placed on the skill they executed
    assert "`pd` executed the `idmp` plan" in report and "`incremental_nn` executed the `idmp` plan" in report


@pytest.mark.slow
def test_a_too_small_model_is_a_poor_fit_that_names_the_keys_to_change(too_small_run: Path) -> None:
    verdict = _verdict((too_small_run / "report.md").read_text(encoding="utf-8"))
    fit = next(i for i, v in enumerate(verdict) if v.startswith("- Fit"))
    assert "**poor**" in verdict[fit]
    advice = []
    for line in verdict[fit + 1 :]:
        if not line.startswith("  - **What to change:**"):
            break
        advice.append(line)
    text = "\n".join(advice)
    assert "`dmp.n_kernels" in text and "`idmp.max_increments" in text and "raise" in text
    assert any(v.startswith("- Growth") and "stopped at its cap" in v for v in verdict)


@pytest.mark.slow
def test_an_envelope_violation_is_in_the_reports_first_lines(too_small_run: Path) -> None:
    report = (too_small_run / "report.md").read_text(encoding="utf-8")
    rows = scores.read(too_small_run / "scores.csv")
    outside = {s.method for s in rows if s.metric == "envelope_violations" and s.value > 0}
    assert outside  # the tight envelope is left by some controller
    first = report.splitlines()[:FIRST_LINES]
    for controller in outside:
        (line,) = [v for v in first if v.startswith(f"- Execution (`{controller}`)")]
        assert "**left its envelope**" in line and "s outside" in line and "× the bound" in line
        count = next(s.value for s in rows if s.method == controller and s.metric == "envelope_violations")
        assert f"{count:.0f} violation(s)" in line
    assert re.search(r"\*\*What to change:\*\* .*`controller\.envelope\.v(0|inf)`", "\n".join(first))


def test_the_papers_experiments_keep_their_report(finished_run: Path) -> None:
    """``experiment=quick`` (``exp.report=paper``): the paper's sections and its ordering, no verdict."""
    report = (finished_run / "report.md").read_text(encoding="utf-8")
    assert report.startswith("# Report: experiment `quick` (self)")
    assert "## Experiment 1: accuracy" in report and "### The paper's ordering" in report
    assert "## Verdict" not in report and "skill_" not in report
    assert not list((finished_run / "report").glob("skill_*.png"))
