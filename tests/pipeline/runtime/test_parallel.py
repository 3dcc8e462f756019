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
