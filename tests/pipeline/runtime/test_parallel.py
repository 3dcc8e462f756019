"""Stages that use every core: cases run in worker processes give the same artifacts, value for value,
as in one process; the number of workers follows ``jobs`` and stays one inside a parallel sweep."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from pipeline.runtime import parallel
from tests.conftest import InProcess, Pipeline


def _square_and_pid(x: int) -> tuple[int, int]:
    return x * x, os.getpid()


def test_results_keep_the_order_of_the_tasks_in_worker_processes() -> None:
    tasks = [(i,) for i in range(40)]
    out = parallel.map_ordered(_square_and_pid, tasks, jobs=2, desc="t", unit="task", enabled=False)
    assert [v for v, _ in out] == [i * i for i in range(40)]
    assert os.getpid() not in {pid for _, pid in out}  # ran in the workers


def test_one_job_or_few_tasks_run_here() -> None:
    out = parallel.map_ordered(_square_and_pid, [(3,), (4,)], jobs=2, desc="t", unit="task", enabled=False)
    assert out == [(9, os.getpid()), (16, os.getpid())]


def test_effective_jobs() -> None:
    assert parallel.effective_jobs(3, in_parallel_sweep=True) == 3  # asked for: given
    assert parallel.effective_jobs(None, in_parallel_sweep=True) == 1
    assert parallel.effective_jobs(None, in_parallel_sweep=False) == max(1, os.cpu_count() or 1)
    with pytest.raises(ValueError, match="jobs must be >= 1"):
        parallel.effective_jobs(0, in_parallel_sweep=False)


@pytest.mark.slow
def test_jobs_zero_is_a_clean_error(pipeline: Pipeline) -> None:
    proc = pipeline("stage=ingest", "jobs=0", check=False)
    assert proc.returncode == 2 and "jobs must be >= 1" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.slow
def test_two_workers_give_the_artifacts_of_one(inprocess: InProcess, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(parallel, "MIN_TASKS_PER_WORKER", 1)  # so this small run does go parallel
    overrides = (
        "stage=all",
        "record=false",
        "sim.cases=null",
        "controller.methods=[pd,incremental_nn,incremental_nn_scratch]",
    )
    runs = {jobs: inprocess(f"jobs{jobs}", *overrides, f"jobs={jobs}") for jobs in (1, 2)}
    for name in ("scores.csv", "metrics.json", "simulate/summary.json", "grow_idmp/rollouts.npz"):
        one, two = (Path(runs[j]) / name for j in (1, 2))
        if name.endswith(".npz"):
            import numpy as np

            with np.load(one) as a, np.load(two) as b:
                arrays = [k for k in a.files if k != "__meta__"]  # the metadata holds wall times
                assert a.files == b.files and all(np.array_equal(a[k], b[k]) for k in arrays), name
        else:
            assert one.read_bytes() == two.read_bytes(), name


def _note_and_return_pid(marker: str) -> int:
    import logging

    logging.getLogger("tests.detached").info("detached call in %d", os.getpid())
    Path(marker).write_text("started")
    return os.getpid()


def _fail(message: str) -> None:
    from pipeline.runtime.errors import DataError

    raise DataError(message)


def _begin_and_fail(name: str, rd, cfg, progress: bool, jobs: int = 1) -> None:
    rd.begin(name)  # the stage's old artifacts are withdrawn, as a failing stage's are
    _fail(f"{name}: broken on purpose")


def test_a_detached_call_runs_in_a_worker_at_once_and_logs_here(tmp_path: Path, caplog) -> None:
    import time

    marker = tmp_path / "started"
    with caplog.at_level("INFO"):  # the level when it is detached is the worker's
        call = parallel.detach(_note_and_return_pid, str(marker), jobs=2)
        deadline = time.monotonic() + 120
        while not marker.exists() and time.monotonic() < deadline:  # before anyone asks for the result
            time.sleep(0.05)
        assert marker.exists()
        pid = call.result()
    assert pid != os.getpid()
    (record,) = [r for r in caplog.records if r.name == "tests.detached"]
    assert record.getMessage() == f"detached call in {pid}" and record.process == pid
    assert call.result() == pid  # asked again: the same value, nothing logged twice
    assert len([r for r in caplog.records if r.name == "tests.detached"]) == 1


def test_what_a_detached_call_raises_is_raised_to_its_caller() -> None:
    from pipeline.runtime.errors import DataError

    call = parallel.detach(_fail, "no such topic /phantom/pose", jobs=2)
    with pytest.raises(DataError, match="no such topic /phantom/pose") as info:
        call.result()
    assert any("in worker process" in note and "_fail" in note for note in info.value.__notes__)


@pytest.mark.slow
def test_the_last_stage_runs_in_a_worker_while_the_recording_is_written(
    inprocess: InProcess, monkeypatch: pytest.MonkeyPatch, caplog
) -> None:
    from pipeline.runtime.errors import DataError
    from tests._rrd_helpers import chunks

    monkeypatch.setattr(parallel, "MIN_TASKS_PER_WORKER", 1)  # so the stages start the workers
    overrides = ("stage=all", "record=true", "jobs=2", "sim.cases=null", "controller.methods=[pd]")
    with caplog.at_level("INFO"):
        run_dir = Path(inprocess("detached", *overrides))
    report_lines = [r for r in caplog.records if r.getMessage().startswith("report: wrote")]
    assert [r.process for r in report_lines] != [os.getpid()] and len(report_lines) == 1
    assert (run_dir / "report.md").read_text(encoding="utf-8").startswith("#")
    recorded = chunks(run_dir / "recording.rrd")
    assert any(e.startswith("/report") for e in recorded) and any(e.startswith("/sim") for e in recorded)

    # The detached stage fails: the recording of the others is still written, then the error raised.
    from pipeline import registry

    monkeypatch.setattr(registry, "run_named_stage", _begin_and_fail)  # what the worker is handed
    (run_dir / "recording.rrd").unlink()
    with pytest.raises(DataError, match="report: broken on purpose"):
        inprocess("detached", *overrides[1:], "stage=report")
    recorded = chunks(run_dir / "recording.rrd")
    assert any(e.startswith("/sim") for e in recorded) and not any(e.startswith("/report") for e in recorded)
    assert not (run_dir / "report.md").exists()  # withdrawn with the stage it came from
