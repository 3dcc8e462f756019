"""The redesign of the pipeline's house changed no result: ``scores.csv`` of the ``quick``, ``letters``
and ``obstacle`` experiments equals, value for value, the tables written by commit e677912 (the last
commit before it), kept in ``tests/baseline/``."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from tests.conftest import REPO, Pipeline

pytestmark = pytest.mark.slow

BASELINE = REPO / "tests" / "baseline"


def _table(path: Path) -> list[tuple[str, str, str, str, str]]:
    with open(path, newline="", encoding="utf-8") as f:
        return [(r["experiment"], r["case"], r["method"], r["metric"], r["value"]) for r in csv.DictReader(f)]


@pytest.mark.parametrize("experiment", ["quick", "letters", "obstacle"])
def test_scores_equal_the_tables_before_the_redesign(experiment: str, tmp_path: Path) -> None:
    run = Pipeline(tmp_path / "runs", [])
    run("stage=all", f"experiment={experiment}", "record=false")
    (run_dir,) = run.run_dirs()
    got, want = _table(run_dir / "scores.csv"), _table(BASELINE / f"{experiment}.scores.csv")
    assert [r[:4] for r in got] == [r[:4] for r in want]  # the same rows, in the same order
    differ = [(g, w[4]) for g, w in zip(got, want) if g[4] != w[4]]  # values as written: repr, exact
    assert not differ, f"{len(differ)} values differ, e.g. {differ[:3]}"
