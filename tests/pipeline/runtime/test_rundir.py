"""What a failed run leaves: :meth:`RunDir.discard_incomplete` and :func:`remove_unused_run_dir` (the
end-to-end runs, through ``python -m pipeline``, are in ``tests/e2e/test_pipeline.py``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.runtime.rundir import RunDir, StageSpec, remove_unused_run_dir

SPECS = (StageSpec("first", (), ()), StageSpec("second", ("first",), ()))
KEYS = {"first": "k1", "second": "k2"}
RECORDS = (".hydra", "pipeline.log")


def _hydra_records(path: Path) -> None:
    (path / ".hydra").mkdir(parents=True)
    (path / ".hydra" / "overrides.yaml").write_text("- data.files=[x.mcap]\n")
    (path / "pipeline.log").write_text("[INFO] run dir ...\n")


def test_an_incomplete_stage_is_discarded_a_marked_one_never(tmp_path: Path) -> None:
    rd = RunDir(tmp_path, SPECS, KEYS)
    rd.begin("first")
    rd.finish("first", 0.0, [])
    (rd.begin("second") / "partial.npz").write_bytes(b"half")  # the stage failed before its marker
    assert rd.discard_incomplete("second") and not rd.stage_dir("second").exists()
    assert not rd.discard_incomplete("first") and rd.is_complete("first")
    # a marker of another configuration (another key) is someone's complete stage: kept too
    assert not RunDir(tmp_path, SPECS, {"first": "other", "second": "k2"}).discard_incomplete("first")
    assert rd.is_complete("first")
    assert not rd.discard_incomplete("second")  # absent: nothing to do


def test_a_run_dir_with_only_the_launchers_records_is_removed(tmp_path: Path) -> None:
    run = tmp_path / "own" / "data.files=x-123abc"
    _hydra_records(run)
    assert remove_unused_run_dir(run, RECORDS) and not run.exists()
    assert (tmp_path / "own").is_dir()  # the experiment's folder is no run: it stays
    assert not remove_unused_run_dir(run, RECORDS)  # already gone


@pytest.mark.parametrize("extra", ["ingest", "scores.csv", "notes.txt"])
def test_a_run_dir_with_anything_else_in_it_stays_whole(tmp_path: Path, extra: str) -> None:
    run = tmp_path / "run"
    _hydra_records(run)
    (run / extra).mkdir() if "." not in extra else (run / extra).write_text("x")
    assert not remove_unused_run_dir(run, RECORDS)
    assert sorted(p.name for p in run.iterdir()) == sorted([*RECORDS, extra])


def test_without_records_only_an_empty_directory_goes(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    assert remove_unused_run_dir(tmp_path / "empty") and not (tmp_path / "empty").exists()
    _hydra_records(tmp_path / "run")
    assert not remove_unused_run_dir(tmp_path / "run")  # .hydra is only known as a record when named
    assert (tmp_path / "run" / ".hydra" / "overrides.yaml").exists()
