"""Artifacts of ``score``: one tidy table of every score, and its flat copy for DVC.

``scores.csv``
    columns exactly :data:`COLUMNS`; values written with ``repr`` so they round-trip exactly.  The
    experiments' checks (style MSE ratios, interpolation steps, plan clearance) are rows too.
``metrics.json``
    flat numbers for DVC: ``<method>/<metric>`` (mean over cases) and ``<case>/<method>/<metric>``.
``timings.json``
    wall times of fits, growth and simulated runs: kept out of the scores, so the same config gives
    the same ``scores.csv``, value for value.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SCORES = "scores.csv"
METRICS = "metrics.json"
TIMINGS = "timings.json"
COLUMNS = ("experiment", "case", "method", "metric", "value")
#: The trajectory metrics the recordings draw as bar charts (a run's score tab, a sweep's compare.rrd).
CHARTED = ("mse_mm2", "max_dev_mm", "dtw_mm")


@dataclass(frozen=True, kw_only=True)
class Score:
    """One row of ``scores.csv``."""

    experiment: str
    case: str
    method: str
    metric: str
    value: float


def to_csv(rows: Sequence[Score]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(COLUMNS)
    for r in rows:
        writer.writerow([r.experiment, r.case, r.method, r.metric, repr(float(r.value))])
    return buf.getvalue()


def read(path: Path) -> list[Score]:
    with open(path, newline="", encoding="utf-8") as f:
        return [
            Score(
                experiment=r["experiment"],
                case=r["case"],
                method=r["method"],
                metric=r["metric"],
                value=float(r["value"]),
            )
            for r in csv.DictReader(f)
        ]


def flat_metrics(rows: Sequence[Score]) -> dict[str, float]:
    out: dict[str, float] = {}
    by_key: dict[str, list[float]] = {}
    for r in rows:
        out[f"{r.case}/{r.method}/{r.metric}"] = r.value
        by_key.setdefault(f"{r.method}/{r.metric}", []).append(r.value)
    means = {k: float(np.mean(v)) for k, v in by_key.items()}
    return {**dict(sorted(means.items())), **dict(sorted(out.items()))}


def pivot(rows: Sequence[Score], metric: str) -> dict[str, dict[str, float]]:
    """``{case: {method: value}}`` of one metric."""
    out: dict[str, dict[str, float]] = {}
    for r in rows:
        if r.metric == metric:
            out.setdefault(r.case, {})[r.method] = r.value
    return out
