"""Stage ``fit_dmp``: the DMP (1)-(5) and DMP+ baselines of every task.

For each task of the plan (:mod:`pipeline.contracts.plan`) and each kernel placement it compares:

* the *base* DMP on the task's base demonstrations (saved: ``grow_idmp`` grows it);
* ``method=dmp``: for experiment 1 (``kind=self``) the base DMP itself; otherwise a DMP fitted directly
  to the target (the oracle that saw the new trajectory);
* ``method=dmp_plus``: DMP+ fitted to the same demonstration as ``dmp``, once per DMP+ solver;
* ``method=dmp_base`` (kinds styles/transfer): the base DMP generalised to the target's start, goal and
  duration -- what the IDMP starts from.

The same seeded kernels serve DMP, DMP+ and (through the base) IDMP, as the paper compares them.
Artifacts: the base models and their index (:mod:`pipeline.contracts.models`) and the rollouts
(:mod:`pipeline.contracts.rollouts`).
"""

from __future__ import annotations

import functools
import logging
import shutil
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

import idmp
from idmp.sizing import AUTO
from pipeline.contracts import models, rollouts
from pipeline.contracts import plan as plan_contract
from pipeline.contracts.plan import Kind
from pipeline.contracts.rollouts import Method, Rollout, method_label
from pipeline.contracts.stage import StageConfig, StageContext
from pipeline.processing.model_factory import auto_kernels, make, rollout_to, sized_dmp
from pipeline.processing.preprocess import AlignedDemo
from pipeline.runtime import artifacts
from pipeline.runtime.progress import progress
from pipeline.skills.history import history
from pipeline.skills.store import SkillRef, SkillStore, StoredVersion
from pipeline.viz.recording import (
    REFERENCE,
    colour,
    log_path,
    log_series,
    log_task_frames,
    log_trace,
    spatial3d_per_group,
)

if TYPE_CHECKING:  # annotations only: the schema is not the stage's code (its cache key)
    from pipeline.config import DMPConfig, SkillsConfig

log = logging.getLogger(__name__)

ROOT = "/dmp"
#: Growing a stored skill: its line of versions (:func:`lineage_of`), for the recording.
LINEAGE = "lineage.json"


def fit(cls: type, dmp_cfg: DMPConfig, demos: Sequence[AlignedDemo], **override: Any) -> tuple[Any, float]:
    """A model of ``cls`` fitted to one or several aligned demonstrations, and its wall time; ``auto``
    gains follow the kernel count (:func:`~pipeline.processing.model_factory.sized_dmp`), which
    ``override`` gives when the section's is ``auto``."""
    start = time.perf_counter()
    size = sized_dmp(dmp_cfg, demos, override.pop("n_kernels", None))
    model = make(cls, dmp_cfg, **size, **override)
    if len(demos) == 1:
        (d,) = demos
        model.fit(d.t, d.x, d.xd, d.xdd)
    else:
        model.fit([d.t for d in demos], [d.x for d in demos], [d.xd for d in demos], [d.xdd for d in demos])
    return model, time.perf_counter() - start


def stored_skill(skills: SkillsConfig, plan: plan_contract.Plan) -> StoredVersion | None:
    """The stored version the plan grows (read from ``skills.store``, verified), or None."""
    if not plan.grows_stored_skill:
        return None
    stored = SkillStore(skills.store).get(SkillRef(str(plan.skill), plan.skill_version))
    log.info("fit_dmp: the base is the stored skill %s (%s); no DMP fitted", stored.ref, stored.model_path)
    return stored


def lineage_of(skills: SkillsConfig, stored: StoredVersion) -> list[dict[str, Any]]:
    """Per version of the stored skill's line, oldest first, up to the one grown: its increments
    (cumulative), network size and first-second tracking error -- what the recording draws."""
    rows = {r.version: r for r in history(SkillStore(skills.store), stored.name)}
    line, k = [], stored.version
    while k is not None and k in rows:
        line.append(rows[k])
        k = rows[k].parent
    return [
        {
            "version": r.version,
            "increments": r.n_increments,
            "centres": r.n_centres,
            "first_second_mm": r.first_second_mm,
        }
        for r in reversed(line)
    ]


def n_weights(model: Any) -> int:
    """Learnt weights per dimension: a DMP's kernels (DMP+: a weight and a bias each); a grown IDMP's
    2 n + M (theta, theta_C and one per increment)."""
    if isinstance(model, idmp.IDMP):
        return 2 * model.dmp.n_kernels + model.n_increments_
    return int(model.weights_.shape[0])


def run(ctx: StageContext) -> list[Path]:
    aligned = plan_contract.load_aligned(ctx.input("align"))
    plan = plan_contract.load_plan(ctx.input("align"))
    dmp_cfg = ctx.cfg.dmp
    placements = plan.placements_or(dmp_cfg.placement.value)
    bases: dict[str, tuple[Any, float]] = {}
    index = models.ModelIndex()
    out: list[Rollout] = []
    outputs: list[Path] = []
    stored = stored_skill(ctx.cfg.skills, plan)
    if stored is not None and stored.network_path is not None:
        copy = functools.partial(shutil.copyfile, stored.network_path)
        outputs.append(artifacts.write_with(ctx.out / models.STORED_NETWORK, copy))
    if stored is not None:
        outputs.append(artifacts.save_json(ctx.out / LINEAGE, lineage_of(ctx.cfg.skills, stored)))
    for task in progress(plan.tasks, desc="fit_dmp", unit="case", enabled=ctx.progress):
        target = aligned[task.target]
        # dmp.n_kernels=auto: sized once per task, on the base's demonstrations, for every model of it
        n_kernels = task.n_kernels
        if n_kernels is None and dmp_cfg.n_kernels == AUTO and stored is None:
            n_kernels = auto_kernels(dmp_cfg, [aligned[k] for k in task.base])
            log.info("fit_dmp: %s: %d kernels (dmp.n_kernels=auto)", task.case, n_kernels)
        for placement in placements:
            over: dict[str, Any] = {"placement": placement}
            if n_kernels is not None:
                over["n_kernels"] = n_kernels
            file = models.base_model_file(task.base_name, placement, first=placement == placements[0])
            if file not in bases and stored is not None:  # the stored skill is the base: nothing fitted
                bases[file] = (stored.model(), 0.0)
                copy = functools.partial(shutil.copyfile, stored.model_path)
                outputs.append(artifacts.write_with(ctx.out / file, copy))
            elif file not in bases:
                bases[file] = fit(idmp.DMP, dmp_cfg, [aligned[k] for k in task.base], **over)
                outputs.append(artifacts.write_with(ctx.out / file, bases[file][0].save))
            index.add(task.case, placement, file)
            fitted = [(Method.dmp if plan.kind is Kind.self else Method.dmp_base, bases[file], "local")]
            if plan.kind is not Kind.self:
                fitted.append((Method.dmp, fit(idmp.DMP, dmp_cfg, [target], **over), "local"))
            for solver in plan.dmp_plus_solvers:
                fitted.append(
                    (Method.dmp_plus, fit(idmp.DMPPlus, dmp_cfg, [target], solver=solver, **over), solver)
                )
            for method, (model, fit_s), solver in fitted:
                label = method_label(method, placement, solver, show_placement=plan.compares_placements)
                y = rollout_to(model, target.t, target.x)
                n = n_weights(model)
                out.append(
                    Rollout(
                        case=task.case,
                        method=method,
                        label=label,
                        t=target.t,
                        y=y,
                        target=target.x,
                        fit_s=fit_s,
                        n_params=n,
                        placement=placement,
                        solver=solver,
                    )
                )
    outputs.append(models.save_index(ctx.out, index))
    outputs.append(rollouts.save(ctx.out, out))
    log.info("fit_dmp: %d base DMP(s), %d rollouts", len(bases), len(out))
    return outputs


def model_entity(case: str, label: str) -> str:
    """``/dmp/<case>/<label>``: a baseline's rollout (``label`` its method), or the case's ``demo``."""
    return f"{ROOT}/{case}/{label}"


def lineage_entity(key: str) -> str:
    """``/dmp/lineage/<key>``: a stored skill's versions (``increments``, ``centres``, ``first_second_mm``,
    ``version``)."""
    return f"{ROOT}/lineage/{key}"


def record(rec: rr.RecordingStream, stage_dir: Path, cfg: StageConfig) -> None:
    """``/dmp/<case>/<method>``: each rollout over ``time``; ``/dmp/<case>/demo``: the demonstration;
    growing a stored skill, ``/dmp/lineage/*``: its versions on timeline ``version`` (network size,
    first-second tracking error, increments) and, on ``increment``, the version each increment is in."""
    if (stage_dir / LINEAGE).exists():
        line = artifacts.load_json(stage_dir / LINEAGE)
        versions = np.array([v["version"] for v in line])
        for key in ("increments", "centres", "first_second_mm"):
            values = np.array([np.nan if v[key] is None else v[key] for v in line], dtype=float)
            log_series(rec, lineage_entity(key), "version", versions, values, also_time=True)
        at = np.array([v["increments"] for v in line])
        log_series(rec, lineage_entity("version"), "increment", at, versions, also_time=True)
    seen: set[str] = set()
    found = rollouts.load(stage_dir)
    log_task_frames(rec, ROOT, rollouts.targets_by_case(found))
    for r in found:
        if r.case not in seen:
            seen.add(r.case)
            log_path(rec, model_entity(r.case, "demo"), r.target, REFERENCE)
        log_trace(rec, model_entity(r.case, r.label), r.t, r.y, colour(r.label), label=r.label)


def views(stage_dir: Path, cfg: StageConfig) -> rrb.Container | rrb.View:
    """The baselines' rollouts in 3-D, coloured by method (from above for planar skills)."""
    found = rollouts.load(stage_dir) if (stage_dir / rollouts.ROLLOUTS).exists() else []
    view = spatial3d_per_group(ROOT, "dmp: baseline rollouts (m)", rollouts.targets_by_case(found))
    if not (stage_dir / LINEAGE).exists():
        return view
    plots = [
        rrb.TimeSeriesView(origin=lineage_entity(key), name=name)
        for key, name in (
            ("centres", "network centres per version"),
            ("first_second_mm", "first-second tracking error per version (mm)"),
            ("increments", "increments per version"),
            ("version", "version of each increment"),
        )
    ]
    return rrb.Horizontal(view, rrb.Vertical(*plots), name="dmp: base and the stored skill's lineage")
