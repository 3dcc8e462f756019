"""Stage ``score``: every method's rollout against its target, every simulated run, and the
experiments' checks, as one tidy table (:mod:`pipeline.contracts.scores`).

Metric names carry their units (positions are metres; errors are reported in millimetres):

``mse_mm2``      mean squared Euclidean error, mm^2 (:func:`idmp.metrics.mse` on mm: the mean over
                 samples of the squared distance, so a planar skill stored in 3-D scores as in 2-D)
``rmse_m``       root mean squared Euclidean distance, metres (:func:`idmp.metrics.rmse`)
``max_dev_mm``   largest point-wise deviation, mm
``dtw_mm``       dynamic-time-warping distance, mm (:func:`idmp.metrics.dtw_distance` on mm)
``jerk_m2_s5``   integrated squared jerk of the rollout, m^2/s^5 (:func:`idmp.metrics.jerk_cost`; smoothness)
``n_params``     learnt weights per dimension
``increments``   IDMP only: nodes added (M)
``final_e_m``    IDMP only: Algorithm 1's stop criterion e = sum |x - x^N| of the grown skill, metres

Simulated runs: one row set per run, ``case`` the executed trajectory and ``method`` the controller;
metrics of :mod:`pipeline.sim.scoring`.  The checks of the paper's claims:
:mod:`pipeline.stages.score.claim_checks`.
``timings.json``: ``fit_s`` per ``<case>/<method>`` (fit or growth) and the simulate stage's wall time
and real-time factor per run.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from idmp import metrics as idmp_metrics
from pipeline.contracts import plan as plan_contract
from pipeline.contracts import rollouts, runs, scores
from pipeline.contracts.rollouts import Method, Rollout
from pipeline.contracts.scores import CHARTED, Score
from pipeline.contracts.stage import StageConfig, StageContext
from pipeline.runtime import artifacts
from pipeline.runtime.parallel import MIN_TASKS_PER_WORKER, map_ordered
from pipeline.sim.scoring import run_metrics
from pipeline.stages.score import claim_checks as checks
from pipeline.viz.recording import colour

log = logging.getLogger(__name__)

ROOT = "/score"
MM = 1e3


#: Above this many cases the score charts draw each method's mean over the cases instead.
CHART_CASES = 12


def chart_entity(metric: str, case: str | None = None, method: str | None = None) -> str:
    """``/score/charts/<metric>``, the chart of a charted metric, and ``.../<case>/<method>``, one bar of
    it (``case`` is ``mean_of_<n>_cases`` when more than :data:`CHART_CASES` are charted)."""
    return "/".join([f"{ROOT}/charts/{metric}", *(p for p in (case, method) if p is not None)])


def mean_of(n_cases: int) -> str:
    """The chart's case of a method's mean over ``n_cases`` cases."""
    return f"mean_of_{n_cases}_cases"


def table_entity(metric: str | None = None) -> str:
    """``/score/table``, every score as one table, or ``/score/tables/<metric>``, one metric's."""
    return f"{ROOT}/table" if metric is None else f"{ROOT}/tables/{metric}"


def _bars(
    cases: list[str], methods: list[str], value: dict[tuple[str, str, str], float], metric: str
) -> list[tuple[str, float, float, str]]:
    """``(entity, abscissa, value, method)`` of every bar of ``metric``'s chart: per (case, method), the
    bars of one case side by side with a gap between cases; or, beyond :data:`CHART_CASES` cases, per
    method its mean over the cases it has."""
    bars: list[tuple[str, float, float, str]] = []
    if len(cases) > CHART_CASES:
        for m in methods:
            have = [value[c, m, metric] for c in cases if (c, m, metric) in value]
            if have:
                entity = chart_entity(metric, mean_of(len(have)), m)
                bars.append((entity, float(len(bars)), float(np.mean(have)), m))
        return bars
    slot = 0
    for case in cases:
        present = [m for m in methods if (case, m, metric) in value]
        for m in present:
            bars.append((chart_entity(metric, case, m), float(slot), value[case, m, metric], m))
            slot += 1
        slot += 1 if present else 0  # a gap between cases
    return bars


def trajectory_metrics(y: np.ndarray, x: np.ndarray) -> dict[str, float]:
    """Errors of rollout ``y`` against target ``x`` (both (T, d), metres)."""
    return {
        "mse_mm2": float(idmp_metrics.mse(y * MM, x * MM)),
        "rmse_m": float(idmp_metrics.rmse(y, x)),
        "max_dev_mm": float(idmp_metrics.max_deviation(y * MM, x * MM)),
        "dtw_mm": float(idmp_metrics.dtw_distance(y * MM, x * MM)),
    }


def rollout_rows(experiment: str, r: Rollout) -> list[Score]:
    values = trajectory_metrics(r.y, r.target)
    values["jerk_m2_s5"] = float(idmp_metrics.jerk_cost(r.t, r.y))
    values["n_params"] = float(r.n_params)
    if r.grown:
        values["increments"] = float(r.increments)
        values["final_e_m"] = float(r.errors[-1])
    return [
        Score(experiment=experiment, case=r.case, method=r.label, metric=k, value=v)
        for k, v in values.items()
    ]


def run_rows(stage_dir: Path, experiment: str, window: float, entry: runs.RunEntry) -> list[Score]:
    """The rows of one simulated run."""
    values = run_metrics(runs.load_run(stage_dir / entry.file), window=window)
    return [
        Score(experiment=experiment, case=entry.case, method=entry.controller, metric=k, value=v)
        for k, v in values.items()
    ]


def _rows_of(experiment: str, records: list[Rollout]) -> list[Score]:
    return [row for r in records for row in rollout_rows(experiment, r)]


def _batches(items: list, n: int) -> list[list]:
    """``items`` in ``n`` consecutive batches (as equal as possible), so few tasks carry the work."""
    size = max(1, -(-len(items) // max(n, 1)))
    return [items[i : i + size] for i in range(0, len(items), size)]


def _method_rank(label: str) -> int:
    """The table lists the plain methods in :class:`Method` order, then the others by name."""
    names = [m.value for m in Method]
    return names.index(label) if label in names else len(names)


def run(ctx: StageContext) -> list[Path]:
    experiment = ctx.cfg.exp.name
    plan = plan_contract.load_plan(ctx.input("align"))
    case_order = {t.case: i for i, t in enumerate(plan.tasks)}
    records = [
        *rollouts.load(ctx.input("fit_dmp")),
        *rollouts.load(ctx.input("grow_idmp"), with_history=False),
    ]
    records.sort(key=lambda r: (case_order[r.case], _method_rank(r.label), r.label))
    # Batches of rollouts (DTW is the cost) and one task per simulated run, in order, on every worker.
    batches = [(experiment, b) for b in _batches(records, MIN_TASKS_PER_WORKER * ctx.jobs)]
    sim_dir, window = ctx.input("simulate"), ctx.cfg.sim.first_window
    entries = [(sim_dir, experiment, window, e) for e in runs.load_summary(sim_dir)[1]]
    bar = {"jobs": ctx.jobs, "enabled": ctx.progress}
    rows = [row for b in map_ordered(_rows_of, batches, desc="score", unit="batch", **bar) for row in b]
    rows += [row for r in map_ordered(run_rows, entries, desc="score", unit="run", **bar) for row in r]
    rows += checks.from_artifacts(experiment, ctx.inputs)
    timings = {
        "fit_s": {f"{r.case}/{r.label}": float(r.fit_s) for r in records},
        "simulate": runs.load_timings(ctx.input("simulate")),
    }
    bad = [r for r in rows if not np.isfinite(r.value)]
    if bad:
        log.warning("score: %d non-finite values, e.g. %s", len(bad), bad[0])
    return [
        artifacts.save_text(ctx.out / scores.SCORES, scores.to_csv(rows)),
        artifacts.save_json(ctx.out / scores.METRICS, scores.flat_metrics(rows)),
        artifacts.save_json(ctx.out / scores.TIMINGS, timings),
    ]


def _table(cases: list[str], methods: list[str], cell: dict[tuple[str, str], str], first: str) -> str:
    lines = [f"| {first} | " + " | ".join(methods) + " |", "|" + "---|" * (len(methods) + 1)]
    lines += [f"| {case} | " + " | ".join(cell.get((case, m), "") for m in methods) + " |" for case in cases]
    return "\n".join(lines)


def record(rec: rr.RecordingStream, stage_dir: Path, cfg: StageConfig) -> None:
    """All static, so they show on every timeline:

    ``/score/table`` the whole table as Markdown (case, metric, one column per method);
    ``/score/tables/<metric>`` one Markdown table per metric (cases x methods, the metric's unit in its
    name); ``/score/charts/<metric>/<case>/<method>`` for the :data:`CHARTED` metrics, one bar per
    (case, method) entity -- rerun's bar charts carry no labels, so the entity path (shown in the legend
    and on hover) names metric, case and method, bars of one case side by side, coloured by method.  With
    more than :data:`CHART_CASES` cases, one bar per method,
    ``/score/charts/<metric>/mean_of_<n>_cases/<method>``: its mean over the ``n`` cases it has (the
    tables keep every case), since hundreds of bars are read by no one and each costs ~7 kB in the file.
    Wall-clock times stay out (they are in timings.json), so two runs of one config give recordings
    ``rerun rrd compare`` finds equal."""
    rows = scores.read(stage_dir / scores.SCORES)
    cases = list(dict.fromkeys(r.case for r in rows))
    methods = list(dict.fromkeys(r.method for r in rows))
    metrics = list(dict.fromkeys(r.metric for r in rows))
    value = {(r.case, r.method, r.metric): r.value for r in rows}
    for metric in CHARTED:
        for entity, x, v, m in _bars(cases, methods, value, metric):
            rec.log(entity, rr.BarChart([v], abscissa=[x], color=colour(m)), static=True)
    for metric in metrics:
        cell = {(r.case, r.method): f"{r.value:.4g}" for r in rows if r.metric == metric}
        doc = f"### {metric}\n\n" + _table(cases, methods, cell, "case")
        rec.log(table_entity(metric), rr.TextDocument(doc, media_type="text/markdown"), static=True)
    lines = ["| case | metric | " + " | ".join(methods) + " |", "|" + "---|" * (len(methods) + 2)]
    for case in cases:
        for metric in metrics:
            cells = {m: f"{value[case, m, metric]:.4g}" for m in methods if (case, m, metric) in value}
            lines.append(f"| {case} | {metric} | " + " | ".join(cells.get(m, "") for m in methods) + " |")
    rec.log(table_entity(), rr.TextDocument("\n".join(lines), media_type="text/markdown"), static=True)


def views(stage_dir: Path, cfg: StageConfig) -> rrb.Container | rrb.View:
    """The tables beside the bar charts, one charted metric per sub-tab (one unit each, named in the
    metric), so that each chart has the height its legend of case / method names needs."""
    rows = scores.read(stage_dir / scores.SCORES) if (stage_dir / scores.SCORES).exists() else []
    charted = [m for m in CHARTED if any(r.metric == m for r in rows)]
    metrics = list(dict.fromkeys(r.metric for r in rows))
    return rrb.Horizontal(
        rrb.Tabs(
            rrb.TextDocumentView(origin=table_entity(), name="scores (every metric; units in the names)"),
            *[rrb.TextDocumentView(origin=table_entity(m), name=m) for m in metrics],
        ),
        rrb.Tabs(*[rrb.BarChartView(origin=chart_entity(m), name=f"{m}: case / method") for m in charted]),
        name="score",
    )
