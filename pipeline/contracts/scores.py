"""Artifacts of ``score``: one tidy table of every score, and its flat copy for DVC.

``scores.csv``
    columns exactly :data:`COLUMNS`; values written with ``repr`` so they round-trip exactly.  The
    experiments' checks (style MSE ratios, interpolation steps, plan clearance) are rows too.
``metrics.json``
    flat numbers for DVC: ``<method>/<metric>`` (mean over cases) and ``<case>/<method>/<metric>``;
    with simulated runs also :data:`ENVELOPE`, the envelope violations of all runs together, and
    :data:`RUNS_OUTSIDE`, the runs with at least one (a count a sweep or a CI check can hold to 0).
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
#: The run metric counting a run's envelope violations (also metrics.json's key of their total), and
#: metrics.json's count of the runs with at least one.
ENVELOPE = "envelope_violations"
RUNS_OUTSIDE = "runs_outside_envelope"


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
    counts = [r.value for r in rows if r.metric == ENVELOPE]
    totals = {ENVELOPE: float(sum(counts)), RUNS_OUTSIDE: float(sum(c > 0 for c in counts))} if counts else {}
    return {**(totals if counts else {}), **dict(sorted(means.items())), **dict(sorted(out.items()))}


def envelope_summary(rows: Sequence[Score]) -> str | None:
    """One line on the runs' envelopes, for the end of a run's log: ``"every run of 2 stayed inside its
    envelope"`` or ``"1 of 2 runs left its envelope: pd on case 'x' (1 violation, 21.1 s outside,
    peak 3.05 x the bound)"``; None without simulated runs."""
    runs = {(r.case, r.method): {} for r in rows if r.metric == ENVELOPE}
    if not runs:
        return None
    for r in rows:
        if (r.case, r.method) in runs:
            runs[(r.case, r.method)][r.metric] = r.value
    outside = [(key, m) for key, m in runs.items() if m[ENVELOPE] > 0]
    if not outside:
        return f"every run of {len(runs)} stayed inside its envelope"
    nan = float("nan")
    shown = "; ".join(
        f"{method} on case {case!r} ({m[ENVELOPE]:.0f} violation(s), {m.get('violation_s', nan):.2f} s "
        f"outside, peak {m.get('envelope_max_frac', nan):.2f} x the bound)"
        for (case, method), m in outside
    )
    return f"{len(outside)} of {len(runs)} runs left their envelope: {shown}"


def pivot(rows: Sequence[Score], metric: str) -> dict[str, dict[str, float]]:
    """``{case: {method: value}}`` of one metric."""
    out: dict[str, dict[str, float]] = {}
    for r in rows:
        if r.metric == metric:
            out.setdefault(r.case, {})[r.method] = r.value
    return out
