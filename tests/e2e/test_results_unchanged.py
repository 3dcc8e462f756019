"""No change of the code moves a result unnoticed: ``scores.csv`` of the ``quick``, ``letters`` and
``obstacle`` experiments equals, value for value, the tables kept in ``tests/e2e/baseline/``.

Value for value holds on one kind of processor.  numpy's SIMD loops and OpenBLAS's kernels are chosen
for the CPU at run time, and another choice rounds differently: the same code gave values up to 6e-10
(quick), 1.1e-10 (letters) and 1.7e-7 (obstacle, whose contact dynamics amplify it) apart on an AMD EPYC
(OpenBLAS Haswell kernels, AVX2) and on a Skylake-X (AVX-512).  So the tables carry the fingerprint of
the machine that wrote them (``machine.json``: numpy's CPU features, the BLAS and its kernels): on such a
machine every value must be as written; on any other, within :data:`OTHER_CPU_RTOL`, and the test says
which comparison it made.

History of the tables (CHANGELOG.md has the commits): written before the first house redesign, which
reproduced them exactly; re-measured on purpose when align's idle trim kept the goal, when IDMP growth
took c+Y from a QR of [c | Y] instead of the SVD of c, and when the machine that writes them changed
(the tables then came from the unchanged code of the commit before, on the new machine).
To write them anew on this machine: ``python -m tests.e2e.test_results_unchanged``.
"""

from __future__ import annotations

import csv
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from threadpoolctl import threadpool_info

from tests.conftest import Pipeline

pytestmark = pytest.mark.slow

BASELINE = Path(__file__).resolve().parent / "baseline"
EXPERIMENTS = ("quick", "letters", "obstacle")
#: How far a value may move on a processor other than the tables' (six times the largest drift seen).
OTHER_CPU_RTOL = 1e-6


def machine_fingerprint() -> dict[str, Any]:
    """What decides the rounding of this process's floating point: numpy's version and the CPU features
    its loops dispatch on, and each BLAS with its version and kernels (scipy's is loaded first, so the
    list does not depend on what this process happened to import)."""
    import scipy.linalg  # noqa: F401  (loads scipy's own OpenBLAS)

    features = np._core._multiarray_umath.__cpu_features__
    blas = sorted(
        f"{i['internal_api']} {i['version']} {i.get('architecture')}"
        for i in threadpool_info()
        if i["user_api"] == "blas"
    )
    return {
        "numpy": np.__version__,
        "cpu_features": sorted(k for k, on in features.items() if on),
        "blas": blas,
    }


def _table(path: Path) -> list[tuple[str, str, str, str, str]]:
    with open(path, newline="", encoding="utf-8") as f:
        return [(r["experiment"], r["case"], r["method"], r["metric"], r["value"]) for r in csv.DictReader(f)]


def _relative(a: str, b: str) -> float:
    x, y = float(a), float(b)
    if x == y or (math.isnan(x) and math.isnan(y)):
        return 0.0
    return abs(x - y) / max(abs(x), abs(y))


def _scores(experiment: str, root: Path) -> Path:
    run = Pipeline(root, [])
    run("stage=all", f"experiment={experiment}", "record=false")
    (run_dir,) = run.run_dirs()
    return run_dir / "scores.csv"


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_scores_equal_the_tables_before_the_redesign(experiment: str, tmp_path: Path) -> None:
    got = _table(_scores(experiment, tmp_path / "runs"))
    want = _table(BASELINE / f"{experiment}.scores.csv")
    assert [r[:4] for r in got] == [r[:4] for r in want]  # the same rows, in the same order
    same_machine = json.loads((BASELINE / "machine.json").read_text()) == machine_fingerprint()
    if same_machine:
        differ = [(g, w[4]) for g, w in zip(got, want) if g[4] != w[4]]  # values as written: repr, exact
        assert not differ, f"{len(differ)} values differ, e.g. {differ[:3]}"
        return
    worst = max((_relative(g[4], w[4]), g, w[4]) for g, w in zip(got, want))
    print(f"{experiment}: another processor than the tables'; largest relative difference {worst[0]:.2g}")
    assert worst[0] <= OTHER_CPU_RTOL, f"{worst[1]} was {worst[2]}: beyond what another CPU explains"


def test_a_value_moved_by_more_than_another_cpu_explains_is_caught() -> None:
    """The tolerance path cannot pass everything: a value one part in 1e5 off is beyond it."""
    assert _relative("1.00001", "1.0") > OTHER_CPU_RTOL >= _relative("1.0000000000001", "1.0")


def record() -> None:
    """Write the tables and the fingerprint anew, from runs on this machine."""
    BASELINE.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for experiment in EXPERIMENTS:
            shutil.copyfile(
                _scores(experiment, Path(tmp) / experiment), BASELINE / f"{experiment}.scores.csv"
            )
    (BASELINE / "machine.json").write_text(json.dumps(machine_fingerprint(), indent=1) + "\n")


if __name__ == "__main__":
    sys.exit(record())
