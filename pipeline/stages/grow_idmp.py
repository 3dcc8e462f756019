"""Stage ``grow_idmp``: grow each task's base DMP into an IDMP towards the task's target (Algorithm 1).

* ``kind=self`` / ``transfer``: one single-style skill per task and kernel placement,
  :meth:`idmp.IDMP.fit`; with ``exp.chain`` (transfer) each target's skill continues growing from the
  previous target's, so the last skill holds every transition state 1 -> 2 -> 3 blocks;
* ``kind=styles``: one multi-style skill with common features for all targets, :meth:`idmp.IDMP.fit_styles`.

Growth is one library call per skill with ``max_increments`` (the library shows the progress bar over
the increments); a chained skill continues from its increments, node j being drawn from
``rng([seed, j])``.  For experiment 1 the stage also fits ``dmp_equal_params``: a DMP with as many weights
per dimension as the grown IDMP (``theta``, ``theta_C``: n each, ``theta_U``: M -> 2 n + M kernels), the
control that separates "more parameters" from "incremental growth".

Artifacts: the skills and their index (:mod:`pipeline.contracts.models`), the rollouts with every
transition state (:mod:`pipeline.contracts.rollouts`), ``errors.csv`` (Algorithm 1's e per increment and
case: a DVC plot) and, for styles, the blends (:mod:`pipeline.contracts.blends`).
"""

from __future__ import annotations

import copy
import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

import idmp
from pipeline.contracts import blends, models, rollouts
from pipeline.contracts import plan as plan_contract
from pipeline.contracts.blends import Blend
from pipeline.contracts.plan import Kind, Task
from pipeline.contracts.rollouts import Method, Rollout, method_label, placement_suffix
from pipeline.contracts.stage import StageConfig, StageContext
from pipeline.processing.model_factory import increments_cap, make, rollout_to, sized_dmp
from pipeline.processing.preprocess import AlignedDemo
from pipeline.runtime import artifacts
from pipeline.runtime.errors import DataError
from pipeline.runtime.parallel import map_ordered
from pipeline.runtime.progress import progress, shown
from pipeline.viz.recording import (
    REFERENCE,
    colour,
    log_path,
    log_series,
    log_strips_over,
    log_task_frames,
    shade,
    spatial3d_per_group,
)

if TYPE_CHECKING:  # annotations only: the schema is not the stage's code (its cache key)
    from pipeline.config import IDMPConfig

log = logging.getLogger(__name__)

ROOT = "/idmp"
#: Algorithm 1's e per increment, one column per case (the growth curve; a DVC plot).
ERRORS = "errors.csv"
#: alpha of (30) from style a (0) to style b (1) in ten equal steps: the continuity check needs the ends.
ALPHAS = tuple(float(a) for a in np.linspace(0.0, 1.0, 11))


def _new_skill(base: Any, c: IDMPConfig) -> idmp.IDMP:
    return idmp.IDMP(
        base,
        max_increments=increments_cap(c.max_increments, base.n_kernels),
        tol=c.tol,
        criterion=c.criterion,
        zeta=c.zeta,
        feature_scale=c.feature_scale,
        seed=c.seed,
    )


def _grow(skill: idmp.IDMP, total: int | str, enabled: bool, step: Callable[..., Any], *args: Any) -> float:
    """Grow up to ``total`` increments in one library call ``step(*args)`` (Algorithm 1 stops earlier
    once e < delta), with the library's own progress bar over the increments; returns the wall time."""
    start = time.perf_counter()
    skill.max_increments = increments_cap(total, skill.dmp.n_kernels)
    skill.progress = shown(enabled)
    try:
        step(*args)
    finally:
        skill.progress = False  # a saved skill carries no terminal setting
    return time.perf_counter() - start


def _grown(
    case: str,
    skill: idmp.IDMP,
    demo: AlignedDemo,
    fit_s: float,
    n: int,
    label: str,
    placement: str = "time",
    style: str | None = None,
) -> Rollout:
    t, x = demo.t, demo.x
    history = np.stack([rollout_to(skill.at(m, style=style), t, x) for m in range(skill.n_increments_ + 1)])
    return Rollout(
        case=case,
        method=Method.idmp,
        label=label,
        t=t,
        y=history[-1],
        target=x,
        fit_s=fit_s,
        n_params=2 * n + skill.n_increments_,
        placement=placement,
        style=style,
        increments=skill.n_increments_,
        errors=np.asarray(skill.errors_, dtype=float),
        history=history,
    )


def _grow_styles(
    ctx: StageContext, plan: plan_contract.Plan, aligned: dict[str, AlignedDemo], index: models.ModelIndex
) -> tuple[list[Rollout], list[Path]]:
    task0 = plan.tasks[0]
    targets = {task.case: aligned[task.target] for task in plan.tasks}
    base = models.load_model(ctx.input("fit_dmp"), task0.case)
    if isinstance(base, idmp.IDMP):  # a stored multi-style skill: the session's cases are new styles
        skill = copy.deepcopy(base)
        start = time.perf_counter()
        for case, d in targets.items():
            _check_new_style(skill, case)
            skill.add_style(case, d.t, d.x, d.xd, d.xdd)
        fit_s = time.perf_counter() - start
    else:
        skill = _new_skill(base, ctx.cfg.idmp)
        by_style = [{c: getattr(d, field) for c, d in targets.items()} for field in ("t", "x", "xd", "xdd")]
        fit_s = _grow(skill, ctx.cfg.idmp.max_increments, ctx.progress, skill.fit_styles, *by_style)
    file = models.styles_file(task0.base_name)
    outputs = [artifacts.write_with(ctx.out / file, skill.save)]
    out = []
    for case, demo in targets.items():
        index.add(case, ctx.cfg.dmp.placement.value, file)
        out.append(_grown(case, skill, demo, fit_s, skill.dmp.n_kernels, Method.idmp.value, style=case))
    outputs.append(blends.save(ctx.out, _interpolations(skill, targets)))
    return out, outputs


def _check_new_style(skill: idmp.IDMP, case: str) -> None:
    """A stored skill takes a new style only if it is multi-style and has none of that name."""
    if skill.styles_ == [""]:
        raise DataError(
            f"the stored skill is single-style (grown by exp.kind=transfer or self): it cannot take style "
            f"{case!r}; grow a multi-style skill (exp.kind=styles) from its DMP"
        )
    if case in skill.styles_:
        raise DataError(
            f"the stored skill already has style {case!r} (styles {skill.styles_}): name the new one with "
            "skills.style=NEW"
        )


def _grow_task(
    ctx: StageContext,
    plan: plan_contract.Plan,
    task: Task,
    demo: AlignedDemo,
    placements: list[str],
    chained: dict[str, idmp.IDMP],
) -> tuple[list[Rollout], list[Path], dict[str, idmp.IDMP]]:
    """One task, every placement: the grown skills (continued from ``chained``'s, if any) saved, their
    rollouts (and experiment 1's equal-parameter DMP), the files, and the skills by placement."""
    t, x, xd, xdd = demo.t, demo.x, demo.xd, demo.xdd
    out: list[Rollout] = []
    outputs: list[Path] = []
    skills: dict[str, idmp.IDMP] = {}
    for placement in placements:
        labels = {m: method_label(m, placement, show_placement=plan.compares_placements) for m in Method}
        base = models.load_model(ctx.input("fit_dmp"), task.case, placement)
        if placement in chained:  # the chain: continue the previous task's skill
            skill = copy.deepcopy(chained[placement])
        elif isinstance(base, idmp.IDMP):  # a stored skill already grown: it keeps growing
            skill = copy.deepcopy(base)
        else:
            skill = _new_skill(base, ctx.cfg.idmp)
        fit_s = _grow(skill, ctx.cfg.idmp.max_increments, ctx.progress, skill.fit, t, x, xd, xdd)
        file = models.skill_file(task.case, placement, first=placement == placements[0])
        outputs.append(artifacts.write_with(ctx.out / file, skill.save))
        n = skill.dmp.n_kernels
        out.append(_grown(task.case, skill, demo, fit_s, n, labels[Method.idmp], placement))
        skills[placement] = skill
        if plan.kind is Kind.self:
            n_equal = 2 * n + skill.n_increments_
            start = time.perf_counter()
            size = sized_dmp(ctx.cfg.dmp, [demo], n_kernels=n_equal)
            equal = make(idmp.DMP, ctx.cfg.dmp, **size, placement=placement).fit(t, x, xd, xdd)
            y = rollout_to(equal, t, x)
            fit_s = time.perf_counter() - start
            label = labels[Method.dmp_equal_params]
            out.append(
                Rollout(
                    case=task.case,
                    method=Method.dmp_equal_params,
                    label=label,
                    t=t,
                    y=y,
                    target=x,
                    fit_s=fit_s,
                    n_params=n_equal,
                    placement=placement,
                )
            )
    return out, outputs, skills


def _grow_each(
    ctx: StageContext, plan: plan_contract.Plan, aligned: dict[str, AlignedDemo], index: models.ModelIndex
) -> tuple[list[Rollout], list[Path]]:
    """One skill per task and placement: in parallel, or (``exp.chain``) each task continuing from the
    skills of the one before."""
    placements = plan.placements_or(ctx.cfg.dmp.placement.value)
    tasks = [(ctx, plan, task, aligned[task.target], placements) for task in plan.tasks]
    if ctx.cfg.exp.chain and plan.kind is Kind.transfer:  # exp.chain concerns transfer alone
        results, chained = [], {}
        for task in progress(tasks, desc="grow_idmp", unit="case", enabled=ctx.progress):
            results.append(_grow_task(*task, chained))
            chained = results[-1][2]
    else:
        results = map_ordered(
            _grow_task,
            [(*task, {}) for task in tasks],
            jobs=ctx.jobs,
            desc="grow_idmp",
            unit="case",
            enabled=ctx.progress,
        )
    out: list[Rollout] = []
    outputs: list[Path] = []
    for task, (rolled, files, _) in zip(plan.tasks, results):
        for placement, file in zip(placements, files):
            index.add(task.case, placement, str(file.relative_to(ctx.out)))
        for r in rolled:
            if r.grown:
                log.info(
                    "grow_idmp: %s %s: %d increments, e %.4g -> %.4g",
                    r.case,
                    r.placement,
                    r.increments,
                    r.errors[0],
                    r.errors[-1],
                )
        out += rolled
        outputs += files
    return out, outputs


def run(ctx: StageContext) -> list[Path]:
    aligned = plan_contract.load_aligned(ctx.input("align"))
    plan = plan_contract.load_plan(ctx.input("align"))
    index = models.ModelIndex()
    grow = _grow_styles if plan.kind is Kind.styles else _grow_each
    out, outputs = grow(ctx, plan, aligned, index)
    outputs.append(models.save_index(ctx.out, index))
    outputs.append(rollouts.save(ctx.out, out))
    outputs.append(artifacts.save_text(ctx.out / ERRORS, errors_csv(out)))
    return outputs


def _interpolations(skill: idmp.IDMP, targets: dict[str, AlignedDemo]) -> list[Blend]:
    """Style a -> b blends (30) for consecutive styles, on a's time grid and blended start/goal."""
    names = list(targets)
    out = []
    for a, b in zip(names, names[1:]):
        t = targets[a].t
        for alpha in ALPHAS:
            y = np.asarray(skill.interpolate(a, b, alpha).rollout(t, tau=float(t[-1] - t[0])))
            out.append(Blend(a=a, b=b, alpha=alpha, y=y))
    return out


def errors_csv(out: list[Rollout]) -> str:
    grown = [r for r in out if r.grown]
    length = max(len(r.errors) for r in grown)
    lines = [",".join(["increment", *(f"e_m_{r.case}{placement_suffix(r.placement)}" for r in grown)])]
    for m in range(length):
        lines.append(
            ",".join([str(m), *(repr(float(r.errors[m])) if m < len(r.errors) else "" for r in grown)])
        )
    return "\n".join(lines) + "\n"


#: The error per increment, apart from the 3-D content so its view holds only these series.
ERROR_ROOT = f"{ROOT}/errors"
#: The same errors' decimal logarithm: rerun's plots have no log axis, and a linear one hides a drop
#: over orders of magnitude (obstacle's ~11 -> ~0.01).
LOG10_ERROR_ROOT = f"{ROOT}/errors_log10"


def case_entity(case: str) -> str:
    """``/idmp/<case>``: a grown skill's rollouts (``rollout<suffix>`` over ``increment``), its ``target``
    and, for experiment 1, ``dmp_equal_params``."""
    return f"{ROOT}/{case}"


def error_entity(case: str, suffix: str = "", *, log10: bool = False) -> str:
    """``/idmp/errors/<case>/error<suffix>``: Algorithm 1's error per increment (``errors_log10``: its
    decimal logarithm); ``suffix`` names a placement other than ``time`` (``_random``)."""
    return f"{LOG10_ERROR_ROOT if log10 else ERROR_ROOT}/{case}/error{suffix}"


def record(rec: rr.RecordingStream, stage_dir: Path, cfg: StageConfig) -> None:
    """``/idmp/<case>/rollout`` at every increment (timeline ``increment``), ``/idmp/errors/<case>/error``
    per increment and its log10 ``/idmp/errors_log10/<case>/error``, ``/idmp/<case>/target``;
    ``/idmp/<case>/dmp_equal_params`` for experiment 1; ``/idmp/interpolate/<a>_<b>/<alpha>`` style
    blends (30) for experiment 2.  Placements other than ``time`` suffix the entity
    (``rollout_random``)."""
    found = rollouts.load(stage_dir)
    log_task_frames(rec, ROOT, rollouts.targets_by_case(found))
    # the error plots hold every case: each in a shade of its method's colour, so cases are told apart
    cases = list(dict.fromkeys(r.case for r in found if r.grown))
    for r in found:
        root = case_entity(r.case)
        if not r.grown:
            log_path(rec, f"{root}/{r.label}", r.y, colour(r.label))
            continue
        suffix = placement_suffix(r.placement)
        rgb = shade(colour(r.label), 0.6 * cases.index(r.case) / max(len(cases) - 1, 1))
        log_path(rec, f"{root}/target", r.target, REFERENCE)
        rollout, error = f"{root}/rollout{suffix}", error_entity(r.case, suffix)
        rec.log(rollout, rr.LineStrips3D.from_fields(colors=[rgb]), static=True)
        log10 = error_entity(r.case, suffix, log10=True)
        rec.log(error, rr.SeriesLines(colors=[rgb], names=[f"{r.case} {r.label}"]), static=True)
        rec.log(log10, rr.SeriesLines(colors=[rgb], names=[f"{r.case} {r.label} (log10)"]), static=True)
        m = np.arange(len(r.history))
        log_strips_over(rec, rollout, "increment", m, r.history, also_time=True)
        k = np.arange(len(r.errors))
        log_series(rec, error, "increment", k, r.errors, also_time=True)
        with np.errstate(divide="ignore"):  # e = 0 (an exact fit) has no logarithm: not drawn
            log_series(rec, log10, "increment", k, np.log10(r.errors), also_time=True)
    for b in blends.load(stage_dir):
        log_path(rec, f"{ROOT}/interpolate/{b.a}_{b.b}/{b.alpha:.2f}", b.y)


def _criterion_title(criterion: idmp.StopCriterion) -> str:
    what = "e = sum |x - x^N| over the samples" if criterion is idmp.StopCriterion.sum else criterion.symbol
    return f"stop criterion {what} (m), per increment (m at m s)"


def views(stage_dir: Path, cfg: StageConfig) -> rrb.Container | rrb.View:
    """The rollouts (3-D, from above for planar skills) and the stop criterion per increment; both are
    on ``increment`` and on ``time`` (increment m at m seconds), so the tab shows them on either."""
    found = rollouts.load(stage_dir, with_history=False) if (stage_dir / rollouts.ROLLOUTS).exists() else []
    groups = rollouts.targets_by_case(found)
    mixed = blends.load(stage_dir) if (stage_dir / blends.INTERPOLATIONS).exists() else []
    if mixed:
        groups["interpolate"] = [b.y for b in mixed]
    return rrb.Horizontal(
        spatial3d_per_group(ROOT, "idmp rollouts per increment (m)", groups),
        rrb.Vertical(
            rrb.TimeSeriesView(
                origin=ERROR_ROOT,
                name=_criterion_title(cfg.idmp.criterion),
            ),
            rrb.TimeSeriesView(origin=LOG10_ERROR_ROOT, name="log10 of the stop criterion e (log10 m)"),
        ),
        name="idmp",
    )
