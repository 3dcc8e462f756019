"""No change of the code moves a result unnoticed: ``scores.csv`` of the ``quick``, ``letters`` and
``obstacle`` experiments equals, value for value, the tables kept in ``tests/baseline/``.

They were written by e677912 (before the house redesign, which reproduced them exactly) and re-measured
twice, each time on purpose and said so in the commit: when align's idle trim kept the goal (629d23a;
every result moved), and when IDMP growth took c+Y from a QR of [c | Y] instead of the SVD of c (the
same singular values and rank decision; values moved by at most 1.8e-7 relative in obstacle, 1.3e-10 in
letters, 1.3e-11 in quick)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from tests.conftest import Pipeline

pytestmark = pytest.mark.slow

BASELINE = Path(__file__).resolve().parent / "baseline"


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
