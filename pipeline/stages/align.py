"""Stage ``align``: raw demonstrations -> clean uniform trajectories, and the experiment's tasks.

Every demonstration is aligned by :func:`pipeline.processing.preprocess.align` (``conf/align``).  For a
multi-style experiment (``exp.kind=styles``) the base and the style demonstrations are then mapped onto
a common start and goal (:func:`pipeline.processing.preprocess.align_styles`), which the common features of
(25)-(29) presuppose.

Besides the trajectories the stage writes the experiment as data, the :class:`~pipeline.contracts.plan.Plan`:
for each case, which demonstrations the base DMP is fitted on and which one is the target the skill
is grown towards.  Artifacts: :mod:`pipeline.contracts.plan`.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import rerun as rr
import rerun.blueprint as rrb

from pipeline.contracts import demos as demos_contract
from pipeline.contracts import plan as plan_contract
from pipeline.contracts.plan import Kind, Plan, Task, demo_id
from pipeline.contracts.stage import StageConfig, StageContext
from pipeline.processing import preprocess
from pipeline.runtime.errors import DataError
from pipeline.runtime.progress import progress
from pipeline.viz.recording import grouped, log_task_frames, log_trace, spatial3d_per_group

if TYPE_CHECKING:  # annotations only: the schema is not the stage's code (its cache key)
    from pipeline.config import ExperimentConfig, SkillsConfig

log = logging.getLogger(__name__)

ROOT = "/align"


def make_plan(
    exp: ExperimentConfig, by_case: dict[str, list[int]], skills: SkillsConfig | None = None
) -> Plan:
    """The tasks of the experiment, with experiment 1's within-run comparisons: every case once per
    kernel count of ``exp.n_kernels`` (case ``<case>.k<n>``), and the kernel placements and DMP+
    solvers every task is fitted with.

    With a stored skill (``skills.name``): growing version ``skills.version``, one task per case of the
    logs, in name order, each continuing from the one before (``exp.chain``), none with base
    demonstrations (the base is the stored skill); creating it, the one case of the logs is both the
    base (all its demonstrations with ``exp.fit_all_base_demos``) and the target."""

    def pick(case: str) -> str:
        if case not in by_case:
            raise DataError(
                f"experiment {exp.name!r} needs case {case!r}, which ingest did not find "
                "(data.files/data.cases)"
            )
        indices = by_case[case]
        if exp.fit_demo >= len(indices):
            raise DataError(
                f"case {case!r} has {len(indices)} demonstrations; exp.fit_demo={exp.fit_demo} does not exist"
            )
        return demo_id(case, indices[exp.fit_demo])

    blocks = exp.blocks
    kind = exp.kind
    skill = None if skills is None else skills.name
    if skill is not None:
        tasks = _skill_tasks(exp, by_case, skill, skills.version, skills.style, pick)
    elif kind is Kind.self:
        tasks = [
            Task(case=c, source=c, base=[pick(c)], target=pick(c), base_name=c, base_source=c)
            for c in sorted(by_case)
        ]
    else:
        if len(exp.base) != 1:
            raise DataError(f"exp.kind={kind.value} needs exactly one base case, got exp.base={exp.base}")
        (base,) = exp.base
        pick(base)
        base_ids = [demo_id(base, i) for i in by_case[base]] if exp.fit_all_base_demos else [pick(base)]
        tasks = [
            Task(case=c, source=c, base=base_ids, target=pick(c), base_name=base, base_source=base)
            for c in exp.targets
        ]
    tasks = [
        Task(**{**vars(t), "n_blocks": blocks.get(t.source), "base_n_blocks": blocks.get(t.base_source)})
        for t in tasks
    ]
    counts = list(exp.n_kernels)
    if counts:
        if kind is not Kind.self:
            raise DataError(
                f"exp.n_kernels={counts} repeats cases per kernel count, which only exp.kind=self supports; "
                "use dmp.n_kernels"
            )
        tasks = [
            Task(**{**vars(t), "case": f"{t.case}.k{n}", "base_name": f"{t.base_name}.k{n}", "n_kernels": n})
            for t in tasks
            for n in counts
        ]
    return Plan(
        kind=kind,
        tasks=tasks,
        placements=[p.value for p in exp.placements],
        dmp_plus_solvers=[s.value for s in exp.dmp_plus_solvers],
        skill=skill,
        skill_version=None if skills is None else skills.version,
    )


def _skill_tasks(
    exp: ExperimentConfig,
    by_case: dict[str, list[int]],
    skill: str,
    version: int | None,
    style: str | None,
    pick: Callable[[str], str],
) -> list[Task]:
    """The tasks of a session of a stored skill (see :func:`make_plan`); ``style`` renames the one case
    of a session that adds a style to a multi-style skill."""
    cases = sorted(by_case)
    if version is not None:
        if style is not None and len(cases) != 1:
            raise DataError(f"skills.style={style} names one new style; the logs give the cases {cases}")
        return [
            Task(
                case=style or c,
                source=c,
                base=[],
                target=pick(c),
                base_name=f"{skill}.v{version}",
                base_source=skill,
            )
            for c in cases
        ]
    if len(cases) != 1:
        raise DataError(
            f"creating skill {skill!r} needs the demonstrations of one case; the logs give {cases}: "
            "create it from one recording, then grow it with the others"
        )
    (case,) = cases
    base_ids = [demo_id(case, i) for i in by_case[case]] if exp.fit_all_base_demos else [pick(case)]
    return [Task(case=case, source=case, base=base_ids, target=pick(case), base_name=case, base_source=case)]


def run(ctx: StageContext) -> list[Path]:
    demos = demos_contract.load(ctx.input("ingest"))
    aligned = {
        demo_id(d.source, d.index): preprocess.align(d, ctx.cfg.align)
        for d in progress(demos, desc="align", unit="demo", enabled=ctx.progress)
    }
    by_case: dict[str, list[int]] = {}
    for d in demos:
        by_case.setdefault(d.source, []).append(d.index)
    plan = make_plan(ctx.cfg.exp, by_case, ctx.cfg.skills)
    if plan.kind is Kind.styles:
        members = list(dict.fromkeys([*plan.tasks[0].base, *(t.target for t in plan.tasks)]))
        for key, demo in zip(members, preprocess.align_styles([aligned[k] for k in members])):
            aligned[key] = demo
    n = [len(a.t) for a in aligned.values()]
    log.info(
        "align: %d demonstrations, %d-%d samples, %d tasks (%s)",
        len(aligned),
        min(n),
        max(n),
        len(plan.tasks),
        plan.kind.value,
    )
    return plan_contract.save(ctx.out, aligned, plan)


def aligned_entity(key: str) -> str:
    """``/align/<key>``: one aligned demonstration, by its key in the plan (``<source>/<index>``)."""
    return f"{ROOT}/{key}"


def record(rec: rr.RecordingStream, stage_dir: Path, cfg: StageConfig) -> None:
    """``/align/<source>/<index>``: the aligned trajectory over timeline ``time``."""
    aligned = plan_contract.load_aligned(stage_dir)
    log_task_frames(rec, ROOT, grouped((d.source, d.x) for d in aligned.values()))
    for key, demo in aligned.items():
        log_trace(rec, aligned_entity(key), demo.t, demo.x, label=f"{demo.source} {demo.index}")


def views(stage_dir: Path, cfg: StageConfig) -> rrb.Container | rrb.View:
    """The aligned demonstrations in 3-D (from above when they lie in the z = 0 plane), one sub-tab per
    source when there are several."""
    try:
        demos = list(plan_contract.load_aligned(stage_dir).values())
    except FileNotFoundError:
        demos = []
    return spatial3d_per_group(
        ROOT, "align: aligned demonstrations (m)", grouped((d.source, d.x) for d in demos)
    )
