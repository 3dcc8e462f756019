"""End to end through ``python -m pipeline``, as a user runs it, on a small configuration."""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from pipeline.contracts import blends, models, rollouts, scores
from pipeline.contracts import plan as plan_contract
from pipeline.logs.reader import read_log
from pipeline.logs.writer import write_log
from pipeline.registry import NAMES as STAGE_NAMES
from pipeline.runtime.rundir import MissingInputError
from tests.conftest import InProcess, Pipeline

pytestmark = pytest.mark.slow

METRICS = {"mse_mm2", "rmse_m", "max_dev_mm", "dtw_mm", "jerk_m2_s5", "n_params", "increments", "final_e_m"}
SIM_METRICS = {
    "joint_rms_rad",
    "joint_max_rad",
    "rmse_m",
    "envelope_violations",
    "violation_s",
    "contact_force_err_n",
    "collisions",
    "goal_error_m",
    "first_second_rmse_m",
    "completed",
}


def _scores(run_dir: Path) -> list[dict[str, str]]:
    with open(run_dir / "scores.csv", newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == ["experiment", "case", "method", "metric", "value"]
        return list(reader)


def test_stage_all_scores_the_quick_cases_with_every_method_and_metric(finished_run: Path) -> None:
    rows = _scores(finished_run)
    assert {r["experiment"] for r in rows} == {"quick"}
    assert {r["case"] for r in rows} == {"Angle", "A"}
    # the quick default executes Angle with pd and incremental_nn (stage simulate)
    assert {r["method"] for r in rows} == {
        "dmp",
        "dmp_plus",
        "dmp_equal_params",
        "idmp",
        "pd",
        "incremental_nn",
    }
    assert METRICS <= {r["metric"] for r in rows}
    assert SIM_METRICS <= {r["metric"] for r in rows if r["method"] == "pd"}


def test_every_score_is_finite(finished_run: Path) -> None:
    assert all(math.isfinite(float(r["value"])) for r in _scores(finished_run))


def test_wall_times_are_in_timings_json_not_in_scores(finished_run: Path) -> None:
    assert not any(r["metric"].endswith("fit_s") for r in _scores(finished_run))
    timings = json.loads((finished_run / "score" / scores.TIMINGS).read_text())
    assert "Angle/idmp" in timings["fit_s"] and "Angle/pd" in timings["simulate"]


def test_idmp_grows_the_configured_increments(finished_run: Path) -> None:
    rows = _scores(finished_run)
    increments = {
        r["case"]: float(r["value"]) for r in rows if (r["method"], r["metric"]) == ("idmp", "increments")
    }
    assert increments == {"Angle": 3.0, "A": 3.0}


def test_metrics_json_holds_numbers_for_dvc(finished_run: Path) -> None:
    metrics = json.loads((finished_run / "metrics.json").read_text())
    assert all(isinstance(v, (int, float)) for v in metrics.values())
    assert metrics["idmp/increments"] == 3.0


def test_every_stage_is_complete_and_logged_once(finished_run: Path) -> None:
    for stage in STAGE_NAMES:
        assert (finished_run / stage / "done.json").exists(), stage
    assert (finished_run / "pipeline.log").read_text().count("done in") == len(STAGE_NAMES)


def test_the_recording_is_written(finished_run: Path) -> None:
    assert (finished_run / "recording.rrd").stat().st_size > 0


def test_one_stage_reuses_the_earlier_stages_artifacts(inprocess: InProcess) -> None:
    run_dir = inprocess("default", "stage=[ingest,align,fit_dmp]")
    before = (run_dir / "fit_dmp" / "done.json").read_text()
    inprocess("default", "stage=grow_idmp")
    inprocess("default", "stage=simulate")
    inprocess("default", "stage=score")
    assert (run_dir / "fit_dmp" / "done.json").read_text() == before  # not re-run
    assert (run_dir / "scores.csv").exists()
    # A new idmp setting is a new run dir; it adopts ingest/align/fit_dmp, which do not depend on idmp.
    other = inprocess("increments2", "stage=[grow_idmp,simulate,score]", "idmp.max_increments=2")
    assert json.loads((other / "fit_dmp" / "done.json").read_text()) == json.loads(before)
    assert json.loads((other / "metrics.json").read_text())["idmp/increments"] == 2.0
    # ... but not when what fit_dmp depends on differs
    with pytest.raises(MissingInputError, match="Run stage 'fit_dmp' first"):
        inprocess("kernels7", "stage=grow_idmp", "dmp.n_kernels=7")


def test_missing_input_names_the_stage_to_run_first(pipeline: Pipeline) -> None:
    proc = pipeline("stage=grow_idmp", check=False)
    assert proc.returncode != 0
    assert "Run stage 'ingest' first" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_rerunning_a_stage_invalidates_what_was_built_on_it(inprocess: InProcess) -> None:
    run_dir = inprocess("default", "stage=[ingest,align,fit_dmp,grow_idmp]")
    assert not (run_dir / "scores.csv").exists()
    inprocess("default", "stage=[grow_idmp,simulate,score]")
    assert (run_dir / "scores.csv").exists()
    inprocess("default", "stage=fit_dmp")
    assert not (run_dir / "grow_idmp" / "done.json").exists()
    assert not (run_dir / "scores.csv").exists() and not (run_dir / "metrics.json").exists()  # no stale table
    with pytest.raises(MissingInputError, match="stage 'grow_idmp'"):
        inprocess("default", "stage=score")


def test_an_interrupted_stage_leaves_nothing_a_later_stage_takes_for_complete(
    inprocess: InProcess, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    run_dir = inprocess("default", "stage=[ingest,align,fit_dmp]")
    import pipeline.stages.grow_idmp as grow

    written: list[bool] = []

    def crash(*args, **kwargs):
        written.append((run_dir / "grow_idmp" / "rollouts.npz").exists())
        raise KeyboardInterrupt

    monkeypatch.setattr(grow, "errors_csv", crash)  # dies after the skills, before the marker
    with pytest.raises(KeyboardInterrupt):
        inprocess("default", "stage=grow_idmp")
    assert written == [True]  # it had written outputs ...
    assert not (run_dir / "grow_idmp").exists()  # ... which went with the stage that never completed
    said = (
        f"removed the incomplete grow_idmp/ from {run_dir}; kept the complete stage(s) ingest, align, fit_dmp"
    )
    assert said in caplog.messages
    assert all((run_dir / s / "done.json").exists() for s in ("ingest", "align", "fit_dmp"))
    assert not list(run_dir.rglob(".*.tmp-*"))
    with pytest.raises(MissingInputError):
        inprocess("default", "stage=score")


def test_two_runs_give_identical_scores(finished_run: Path, pipeline: Pipeline) -> None:
    """scores.csv and metrics.json, simulated runs included, are byte-for-byte reproducible (wall times
    live in score/timings.json)."""
    pipeline("stage=all")
    (again,) = pipeline.run_dirs()
    for name in ("scores.csv", "metrics.json"):
        assert (again / name).read_bytes() == (finished_run / name).read_bytes(), name
    assert again.name == finished_run.name  # same overrides -> same run dir name


def test_joblib_sweep_gives_one_run_dir_per_variant_and_compare_reads_them(
    pipeline: Pipeline, tmp_path: Path
) -> None:
    sweep = tmp_path / "sweep"
    pipeline(
        "hydra/launcher=joblib",
        "hydra.launcher.n_jobs=2",
        "idmp.max_increments=1,3",
        f"hydra.sweep.dir={sweep}",
        multirun=True,
    )
    variants = sorted(p.parent for p in sweep.rglob("scores.csv") if p.parent.name != "score")
    assert len(variants) == 2
    assert len({v.name for v in variants}) == 2
    from pipeline.tools.compare import compare

    files = compare(sweep, "mse_mm2")
    assert files["png"].stat().st_size > 1000
    md = files["md"].read_text()
    assert "idmp.max_increments" in md and "| 1 |" in md and "| 3 |" in md
    assert "idmp.max_increments" in files["csv"].read_text().splitlines()[0]


def test_bad_input_data_is_a_clean_error(pipeline: Pipeline) -> None:
    proc = pipeline("data.files=[no/such/log.mcap]", check=False)
    assert proc.returncode != 0
    assert "no/such/log.mcap: no such file" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    ("overrides", "refusal"),
    [
        (("experiment=own", "data.files=[/nonexistent.bag]"), "/nonexistent.bag: no such file"),
        (
            ("data.files=[{data}/lasa/Angle.mcap]", "data.topics.pose=/no/pose"),
            "pose topic '/no/pose' not found",
        ),
        (("dmp.n_kernels=-3",), "dmp.n_kernels = -3: expected"),  # refused before any stage
    ],
)
def test_a_run_failing_before_any_stage_is_complete_leaves_no_run(
    pipeline: Pipeline, data_root: Path, overrides: tuple[str, ...], refusal: str
) -> None:
    """No run directory: no ``.hydra``, no empty stage folder, no empty recording; the error says so."""
    proc = pipeline(*(o.format(data=data_root) for o in overrides), check=False)
    assert proc.returncode == 2 and refusal in proc.stderr and "Traceback" not in proc.stderr
    note = proc.stderr.strip().splitlines()[-1]
    assert note.startswith("no stage of this run is complete: removed its run directory "), proc.stderr
    assert not Path(note.rsplit(" ", 1)[-1]).exists()
    left = [p.relative_to(pipeline.run_root).as_posix() for p in pipeline.run_root.rglob("*")]
    assert all(p.count("/") == 0 for p in left), left  # at most the experiment's empty folder


def test_a_failing_later_stage_keeps_the_complete_stages(
    pipeline: Pipeline, data_root: Path, tmp_path: Path
) -> None:
    """A NaN position in demonstration 0: ingest completes, a later ``stage=align`` call is refused with
    the sample and its time; align's folder goes, ingest and its recording stay."""
    log = read_log(data_root / "lasa" / "Angle.mcap")
    i = int(np.searchsorted(log.t, (log.button_t[0] + log.button_t[1]) / 2))
    log.position[i, 1] = np.nan  # a device fault in the middle of the first demonstration
    write_log(tmp_path / "fault.mcap", log)
    files = f"data.files=[{tmp_path}/fault.mcap]"
    pipeline(files, "stage=ingest")
    (run_dir,) = pipeline.run_dirs()
    # the files' stems and a hash, never their paths (the stems may be cut off by the name's length: the
    # small config's own data.files comes first or second, as the two paths sort)
    assert "pytest" not in run_dir.name and "_tmp_" not in run_dir.name and "data.files=" in run_dir.name
    ingest = (run_dir / "ingest" / "done.json").read_text()
    proc = pipeline(files, "stage=[align,fit_dmp]", check=False)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "fault: demonstration 0: 1 non-finite sample(s) (first at t = " in proc.stderr
    assert "align.drop_nonfinite=true drops them" in proc.stderr and "position_scale" not in proc.stderr
    assert f"removed the incomplete align/ from {run_dir}; kept the complete stage(s) ingest" in proc.stderr
    assert (run_dir / "ingest" / "done.json").read_text() == ingest  # the earlier stage, untouched
    assert not (run_dir / "align").exists() and not (run_dir / "fit_dmp").exists()
    assert (run_dir / "recording.rrd").stat().st_size > 0 and (run_dir / ".hydra").is_dir()


#: experiment -> (its logs' folder, the cases and methods it scores, extra overrides). Obstacle executes
#: the 3-block skill at the nine targets (cases blocks_3_t0..8), with one controller.
SMALL_RUNS = {
    "letters": ("letters", {"w", "z", "k", "l"}, {"dmp", "dmp_plus", "dmp_base", "idmp"}, []),
    "obstacle": (
        "obstacle",
        {"blocks_2", "blocks_3"} | {f"blocks_3_t{k}" for k in range(9)},
        {"dmp", "dmp_plus", "dmp_base", "idmp"},
        ["sim.cases=[blocks_3]"],
    ),
}
#: The experiments' checks of the paper's claims, scored beside the trajectory metrics.
CHECK_METRICS = {
    "mse_ratio_pct",
    "mse_ratio_base_pct",
    "max_interp_step_ratio",
    "plan_min_clearance_m",
    "plan_collisions",
    "plan_goal_error_m",
}


@pytest.fixture(scope="module", params=sorted(SMALL_RUNS))
def small_run(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory, data_root: Path):
    """Experiment 2 or 3 end to end, small: (experiment, run directory)."""
    experiment = request.param
    folder, _, _, extra = SMALL_RUNS[experiment]
    run = InProcess(
        tmp_path_factory.mktemp(experiment) / "runs",
        [
            f"experiment={experiment}",
            f"data.files=[{data_root}/{folder}/*.mcap]",
            "align.n_samples=200",
            "idmp.max_increments=3",
            "controller.methods=[incremental_nn]",
            *extra,
        ],
    )
    return experiment, run("default", "stage=all")


def test_experiments_2_and_3_score_their_cases_and_methods(small_run: tuple[str, Path]) -> None:
    experiment, run_dir = small_run
    _, cases, methods, _ = SMALL_RUNS[experiment]
    rows = [r for r in _scores(run_dir / "score") if r["metric"] not in CHECK_METRICS]
    assert {r["case"] for r in rows} == cases
    assert {r["method"] for r in rows} == methods | {"incremental_nn"}


def test_experiments_2_and_3_scores_are_finite(small_run: tuple[str, Path]) -> None:
    _, run_dir = small_run
    assert all(math.isfinite(float(r["value"])) for r in _scores(run_dir / "score"))


def test_experiments_2_and_3_score_their_checks(small_run: tuple[str, Path]) -> None:
    """The style ratios (letters) or the plans' clearance (obstacle) are scores too."""
    experiment, run_dir = small_run
    expected = "mse_ratio_pct" if experiment == "letters" else "plan_min_clearance_m"
    assert any(r["metric"] == expected for r in _scores(run_dir / "score"))


@pytest.mark.parametrize("small_run", ["letters"], indirect=True)
def test_letters_grow_one_multi_style_skill_and_its_blends(small_run: tuple[str, Path]) -> None:
    """Only the letters experiment grows a multi-style skill, with blends by (30)."""
    _, run_dir = small_run
    grown = run_dir / "grow_idmp"
    assert [p.relative_to(grown).as_posix() for p in (grown / models.SKILLS).iterdir()] == [
        models.styles_file("a")
    ]
    assert (grown / blends.INTERPOLATIONS).exists()


def test_same_name_logs_in_two_folders_stay_two_cases(
    inprocess: InProcess, data_root: Path, tmp_path: Path
) -> None:
    """``day1/session.mcap`` and ``day2/session.mcap``: both sessions reach align, as two cases."""
    for day, src in (("day1", "lasa/Angle.mcap"), ("day2", "letters/A.mcap")):
        (tmp_path / day).mkdir()
        shutil.copyfile(data_root / src, tmp_path / day / "session.mcap")
    run_dir = inprocess(
        "same_name",
        f"data.files=[{tmp_path}/day1/session.mcap,{tmp_path}/day2/session.mcap]",
        "stage=[ingest,align]",
    )
    sources = {d.source for d in plan_contract.load_aligned(run_dir / "align").values()}
    assert sources == {"day1-session", "day2-session"}


def test_growth_stops_on_the_rms_deviation_in_metres(inprocess: InProcess) -> None:
    """``idmp.criterion=rms idmp.tol=...``: each skill grows until its RMS deviation from the target is
    below the tolerance (in metres, whatever the sampling), and the report names the criterion."""
    tol = 1e-4
    run_dir = inprocess(
        "rms",
        "stage=[ingest,align,fit_dmp,grow_idmp,simulate,score,report]",
        "idmp.criterion=rms",
        f"idmp.tol={tol}",
        "idmp.max_increments=30",
    )
    grown = [r for r in rollouts.load(run_dir / "grow_idmp") if r.grown]
    assert any(0 < r.increments < 30 for r in grown)  # the tolerance, not the cap, ended some growth
    for r in grown:
        assert np.all(r.errors[:-1] >= tol) and (r.errors[-1] < tol or r.increments == 30), r.case
        deviation = np.linalg.norm(r.y - r.target, axis=1)  # the grown skill against its target
        np.testing.assert_allclose(r.errors[-1], np.sqrt(np.mean(deviation**2)), rtol=1e-3)
    assert "RMS |x − x^N| (m)" in (run_dir / "report.md").read_text(encoding="utf-8")
