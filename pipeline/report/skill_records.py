"""What the artifacts say about one's own skill: the records the skill report is built from.

Per skill, a :class:`SkillCase`: the demonstration, the DMP's and the grown IDMP's :class:`Fit` and the
skill's :class:`Growth`; per simulated run, an :class:`Execution` with its ``scores.csv`` metrics, when
it was outside its envelope, and its :class:`ExecutedPath` in the demonstration's frame.  Every number
is read from ``scores.csv``, the rollouts, the model files (a skill's cap and tolerance are its own: a
stored skill keeps them) and the run files; judging them is :mod:`pipeline.report.advice`'s, presenting
them :mod:`pipeline.report.own_skill`'s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from idmp import IDMP, StopCriterion
from idmp import metrics as idmp_metrics
from idmp.control.tracking_metrics import outside_envelope
from pipeline.contracts import models, runs
from pipeline.contracts.plan import Kind, Plan
from pipeline.contracts.rollouts import Method, Rollout
from pipeline.contracts.runs import RunEntry
from pipeline.contracts.scores import Score
from pipeline.contracts.stage import StageConfig

MM = 1e3
#: A plan matches its rollout after one constant shift to micrometres (the sim resamples the rollout
#: otherwise than linear interpolation does); another rollout is off by millimetres.
PLAN_MATCH_MM = 0.5


def mm(v: float) -> str:
    """A length in millimetres, to three significant digits."""
    return f"{v:.3g} mm"


@dataclass(frozen=True)
class Fit:
    """How one model reproduces one demonstration (millimetres; times from its start)."""

    model: str
    rms_mm: float
    max_mm: float
    worst_s: float
    worst_frac: float
    n_kernels: int
    increments: int | None
    n_params: int


@dataclass(frozen=True)
class Growth:
    """Algorithm 1 on one skill: this session's increments against its cap, and why it stopped."""

    total: int
    session: int
    cap: int
    criterion: StopCriterion
    tol: float | None
    final: float

    @property
    def reached(self) -> bool | None:
        """Whether the tolerance was reached (None: no tolerance, growth to the cap)."""
        return None if self.tol is None else bool(self.final < self.tol)

    @property
    def capped(self) -> bool:
        """Whether the growth ended at its cap without reaching the tolerance."""
        return self.session >= self.cap and not self.reached

    def value(self, v: float) -> str:
        """A value of the criterion in its units (rms and max in mm; the sum in metres)."""
        return f"{v:.3g} m (sum)" if self.criterion is StopCriterion.sum else mm(v * MM)


@dataclass(frozen=True)
class SkillCase:
    """One demonstration (its ``demo`` id) and the skill grown towards it."""

    case: str
    demo: str
    skill: Rollout
    dmp: Fit | None
    idmp: Fit
    growth: Growth

    @property
    def duration_s(self) -> float:
        return float(self.skill.t[-1] - self.skill.t[0])


@dataclass(frozen=True)
class ExecutedPath:
    """A run's executed pen path in the demonstration's frame and on its clock; ``plan``: the label of
    the rollout it executed, matched to within ``mismatch_mm`` after the constant shift."""

    t: np.ndarray
    x: np.ndarray
    plan: str
    mismatch_mm: float


@dataclass(frozen=True)
class Execution:
    """One simulated run: its entry, its ``scores.csv`` metrics, when it was outside its envelope
    (first and last time, s; None: never or not read) and its path (None: not placed)."""

    entry: RunEntry
    metrics: Mapping[str, float]
    outside: tuple[float, float] | None = None
    path: ExecutedPath | None = None

    def get(self, metric: str) -> float:
        return float(self.metrics.get(metric, float("nan")))

    @property
    def name(self) -> str:
        return str(self.entry.controller)

    @property
    def tracking_mm(self) -> float:
        return self.get("rmse_m") * MM

    @property
    def completed(self) -> bool:
        return self.get("completed") == 1

    @property
    def envelope(self) -> str | None:
        """What the run's envelope promised, ``pen within X mm of the plan`` (``controller.pen_bound``;
        None: the fixed envelope of ``controller.envelope``, a bound on joint errors alone)."""
        bound = self.entry.pen_bound
        return None if bound is None else f"pen within {mm(bound * MM)} of the plan"


def by_run(rows: Sequence[Score]) -> dict[tuple[str, str], dict[str, float]]:
    """``{(case, method): {metric: value}}`` of ``scores.csv``: a rollout's rows, or a run's."""
    out: dict[tuple[str, str], dict[str, float]] = {}
    for s in rows:
        out.setdefault((s.case, s.method), {})[s.metric] = s.value
    return out


def worst_point(t: np.ndarray, y: np.ndarray, target: np.ndarray) -> tuple[float, float, float]:
    """Where ``y`` is furthest from ``target``: (seconds from the start, the share of the target's path
    length travelled by then, the distance in mm)."""
    d = np.linalg.norm(np.asarray(y) - np.asarray(target), axis=1)
    k = int(np.argmax(d))
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(target, axis=0), axis=1))])
    frac = arc[k] / arc[-1] if arc[-1] > 0 else k / max(len(d) - 1, 1)
    return float(t[k] - t[0]), float(frac), float(d[k] * MM)


def fit_of(r: Rollout, score: Mapping[str, float], model: str, n_kernels: int) -> Fit:
    """The fit of rollout ``r``: RMS and max from its ``scores.csv`` rows (``score``), the worst point
    from its arrays."""
    worst_s, frac, worst_mm = worst_point(r.t, r.y, r.target)
    # scores.csv has it; a rollout scored without it is measured as score measures it
    rms = (score["rmse_m"] if "rmse_m" in score else float(idmp_metrics.rmse(r.y, r.target))) * MM
    max_mm = score.get("max_dev_mm", worst_mm)
    return Fit(
        model=model,
        rms_mm=rms,
        max_mm=max_mm,
        worst_s=worst_s,
        worst_frac=frac,
        n_kernels=n_kernels,
        increments=r.increments,
        n_params=r.n_params,
    )


def skill_cases(
    cfg: StageConfig,
    plan: Plan,
    inputs: Mapping[str, Path],
    fitted: Sequence[Rollout],
    grown: Sequence[Rollout],
    rows: Sequence[Score],
) -> list[SkillCase]:
    """Every task's demonstration, its DMP's and its skill's fits, and the skill's growth, in plan order.

    This session's increments are the skill's less those it started with: the stored version's, or in a
    chain (``exp.chain``) those of the task before's skill.
    """
    by = by_run(rows)
    score = lambda r: by.get((r.case, r.label), {})  # noqa: E731
    chained = bool(cfg.exp.chain) and plan.kind is Kind.transfer
    out: list[SkillCase] = []
    for task in plan.tasks:
        skill = next((r for r in grown if r.case == task.case and r.grown), None)
        if skill is None:
            continue
        model = models.load_model(inputs["grow_idmp"], task.case, skill.placement)
        base = models.load_model(inputs["fit_dmp"], task.case, skill.placement)
        start = base.n_increments_ if isinstance(base, IDMP) else 0
        if chained and out:
            start = out[-1].growth.total
        total = int(skill.increments or 0)
        growth = Growth(
            total=total,
            session=total - start,
            cap=int(model.max_increments),
            criterion=StopCriterion(model.criterion),
            tol=model.tol,
            final=float(skill.errors[-1]),
        )
        dmp = next((r for r in fitted if r.case == task.case and r.method is Method.dmp), None)
        out.append(
            SkillCase(
                case=task.case,
                demo=task.target,
                skill=skill,
                dmp=None if dmp is None else fit_of(dmp, score(dmp), "DMP", dmp.n_params),
                idmp=fit_of(skill, score(skill), "IDMP", int(model.dmp.n_kernels)),
                growth=growth,
            )
        )
    return out


def _on(t_from: np.ndarray, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    x = np.pad(x, ((0, 0), (0, max(0, 3 - x.shape[1]))))  # the sim's plans are 3-D
    return np.column_stack([np.interp(t, t_from, x[:, k]) for k in range(x.shape[1])])


def executed_path(
    run: Mapping[str, np.ndarray], scale: float, candidates: Sequence[Rollout]
) -> ExecutedPath | None:
    """A run's ``x_exec`` in the demonstration's frame, ``x_exec + (y[0] - x_plan[0])``.

    The sim's task frame is the plan moved by a constant anchor (``sim.anchor``); ``y`` is the rollout of
    ``candidates`` that the plan ``x_plan`` is: the one it matches best after that shift, on the sim's
    times brought back to the rollout's clock (the run was executed ``scale`` times slower).  None: the
    run has no samples, or no candidate is its plan (a mismatch above :data:`PLAN_MATCH_MM`).
    """
    t_sim, plan, x = (np.asarray(run[k], dtype=float) for k in ("t", "x_plan", "x_exec"))
    best: ExecutedPath | None = None
    for r in candidates if len(t_sim) else ():
        t = r.t[0] + (t_sim - t_sim[0]) / scale
        y = _on(r.t, r.y, t)
        offset = y[0] - plan[0]
        mismatch = float(np.linalg.norm(y - offset - plan, axis=1).max() * MM)
        if best is None or mismatch < best.mismatch_mm:
            best = ExecutedPath(t=t, x=(x + offset)[:, : r.y.shape[1]], plan=r.label, mismatch_mm=mismatch)
    return best if best is not None and best.mismatch_mm <= PLAN_MATCH_MM else None


def executions(
    rows: Sequence[Score], entries: Sequence[RunEntry], sim_dir: Path | None, candidates: Sequence[Rollout]
) -> list[Execution]:
    """Every simulated run with its ``scores.csv`` rows (a run's case and controller are a row's case and
    method) and, from its run file, when it was outside its envelope and its executed path."""
    by = by_run(rows)
    out = []
    for e in entries:
        metrics = by.get((e.case, str(e.controller)), {})
        if sim_dir is None:
            out.append(Execution(entry=e, metrics=metrics))
            continue
        run = runs.load_run(sim_dir / e.file)
        t = np.asarray(run["t"], dtype=float)
        outside = t[outside_envelope(run["e"], run["lower"], run["upper"])] - (t[0] if len(t) else 0.0)
        span = (float(outside[0]), float(outside[-1])) if len(outside) else None
        path = executed_path(run, e.time_scale, [r for r in candidates if r.case == e.skill])
        out.append(Execution(entry=e, metrics=metrics, outside=span, path=path))
    return out
