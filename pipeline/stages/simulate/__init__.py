"""Stage ``simulate``: execute the planned skills on the simulated arm, torque-controlled at 1 kHz.

Which trajectories (read from the artifacts of ``align``, ``fit_dmp`` and ``grow_idmp``):

* ``sim.goals=demo``: every grown skill's rollout as ``grow_idmp`` wrote it (experiment 1: each case;
  experiment 2: every learned style of the multi-style skill), goal = the plan's last point;
* ``sim.goals=obstacle_targets`` (experiment 3): every grown skill generalised by its goal ``g`` to each
  of the nine targets of :mod:`pipeline.geometry.obstacle` (cases ``<case>_t<k>``, k = 0..8 by y);
* ``sim.include_base``: the base DMP first, the same way (experiment 3: the 1-block skill);
* ``sim.cases`` restricts the cases (the ``quick`` default executes one); a name that matches no case
  is a warning, in the log and in the report (``summary.json``'s ``warnings``), naming the cases there are.

Each trajectory is executed with every controller of ``controller.methods``, in the scene ``sim.scene``
(writing plane; or plane plus the obstacle of the task's ``n_blocks`` cubes), against a nominal model
with ``sim.model_error`` relative error.  ``incremental_nn`` carries its network from each trajectory to
the next, in the order above (1 -> 2 -> 3 blocks; w -> z -> k -> l); ``incremental_nn_scratch`` is the
same controller from an empty network every time, the comparison that shows what the reuse buys.

Every plan is checked against the arm's workspace before anything is simulated; an unreachable point
is a :class:`UnreachableTargetError` naming case, sample, time and point (the app prints it, exit 2).
So is its torque: a plan whose nominal joint torque exceeds ``sim.torque_budget`` of ``sim.tau_max``
is a :class:`TooFastError` saying by how much, or with ``sim.time_scaling`` executed that many times
slower (:mod:`pipeline.sim.time_scaling`; the run entry's ``time_scale``).
Artifacts: :mod:`pipeline.contracts.runs`.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from idmp.control import ControllerKind, Envelope, IncrementalRBF
from idmp.control import make_controller as make_library_controller
from pipeline.config import ControllerConfig, Goals, SceneKind
from pipeline.contracts import models, rollouts, runs
from pipeline.contracts import plan as plan_contract
from pipeline.contracts.rollouts import Method
from pipeline.contracts.runs import Controller, RunEntry, library_kind, target_case
from pipeline.contracts.stage import StageConfig, StageContext
from pipeline.geometry.obstacle import OBSTACLE
from pipeline.geometry.paths import as3d
from pipeline.processing.model_factory import generalise, rollout_to
from pipeline.runtime import artifacts
from pipeline.runtime.errors import DataError
from pipeline.runtime.parallel import map_ordered
from pipeline.sim import execute
from pipeline.sim.phantom_kinematics import UnreachableError
from pipeline.sim.placement import Anchor
from pipeline.sim.world import CommandedPlan
from pipeline.stages.simulate import rerun_tab as sim_views
from pipeline.stages.simulate.executed_plans import (
    FittedPlan,
    Trajectory,
    UnreachableTargetError,
    check_reachable,
    check_torques,
    commanded,
    fit_plan,
    make_placement,
    make_scene,
    nominal,
)
from pipeline.stages.simulate.executed_plans import (
    TooFastError as TooFastError,  # the stage's refusals, raised by executed_plans
)

log = logging.getLogger(__name__)
#: What a run's ``previous`` names when its network came from the store (not from a run of this one).
STORED = "stored skill"

ROOT = "/sim"


def select_cases(trajs: list[Trajectory], cases: list[str] | None) -> tuple[list[Trajectory], list[str]]:
    """The trajectories ``sim.cases`` names (a skill, or one of its target cases), in order, and a
    warning for each name that matches none, or for all of them when nothing is left to simulate."""
    if not cases:
        return trajs, []
    wanted = list(dict.fromkeys(str(c) for c in cases))
    kept = [tr for tr in trajs if tr.skill in wanted or tr.case in wanted]
    names = {n for tr in trajs for n in (tr.skill, tr.case)}
    unmatched = [c for c in wanted if c not in names]
    if not unmatched:
        return kept, []
    skills = list(dict.fromkeys(tr.skill for tr in trajs))
    targets = any(tr.case != tr.skill for tr in trajs)
    available = (", ".join(skills) or "none") + (" (each also as <case>_t<k>, k = 0..8)" if targets else "")
    if not kept:
        return kept, [
            f"sim.cases = [{', '.join(wanted)}] matches none of this experiment's cases ({available}): "
            "nothing was simulated; name some of them, or sim.cases=null for all"
        ]
    return kept, [f"sim.cases names {unmatched}, which match no case of this experiment ({available})"]


def trajectories(ctx: StageContext) -> tuple[list[Trajectory], list[str]]:
    """The plans to execute, in execution (and weight-reuse) order, and the warnings of
    :func:`select_cases`."""
    sim = ctx.cfg.sim
    aligned = plan_contract.load_aligned(ctx.input("align"))
    plan = plan_contract.load_plan(ctx.input("align"))
    tasks = plan.tasks
    obstacle = sim.scene is SceneKind.obstacle
    by_targets = sim.goals is Goals.obstacle_targets

    def height(case: str, n_blocks: int | None) -> int | None:
        if not obstacle:
            return None
        if n_blocks is None:
            raise DataError(
                f"simulate: sim.scene=obstacle needs the height of case {case!r}: add it to exp.blocks"
            )
        return n_blocks

    def generalised(case: str, model: Any, t: np.ndarray, x: np.ndarray, h: int | None) -> list[Trajectory]:
        if not by_targets:
            y = as3d(rollout_to(model, t, x))
            return [Trajectory(case, case, t, y, y[-1].copy(), h)]
        targets = OBSTACLE.targets()
        plans = generalise(model, t, x[0], targets)
        return [
            Trajectory(target_case(case, k), case, t, as3d(y), np.asarray(g, dtype=float), h, k)
            for k, (y, g) in enumerate(zip(plans, targets))
        ]

    out: list[Trajectory] = []
    # A stored skill's session executes what it stores: the base DMP when it creates the skill (v1),
    # the grown skill when it grows one (whose base, the stored version, has no demonstrations here).
    if (sim.include_base or plan.creates_skill) and tasks and tasks[0].base:
        task0 = tasks[0]
        demo = aligned[task0.base[0]]
        base = models.load_model(ctx.input("fit_dmp"), task0.case)
        out += generalised(
            task0.base_name, base, demo.t, demo.x, height(task0.base_name, task0.base_n_blocks)
        )
    grown: dict[str, rollouts.Rollout] = {}
    for r in rollouts.load(ctx.input("grow_idmp"), with_history=False):
        if r.method is Method.idmp:
            grown.setdefault(r.case, r)  # the first placement's skill
    for task in [] if plan.creates_skill else tasks:
        r = grown.get(task.case)
        if r is None:
            continue
        h = height(task.case, task.n_blocks)
        if by_targets:
            skill = models.load_model(ctx.input("grow_idmp"), task.case)
            out += generalised(task.case, skill, r.t, as3d(r.target), h)
        else:
            y = as3d(r.y)
            out.append(Trajectory(task.case, task.case, r.t, y, y[-1].copy(), h))
    if sim.anchor is not Anchor.origin:  # recordings in a device frame: each skill moved to its own anchor
        out = [_anchored(tr, sim.anchor.point(tr.goal, tr.x)) for tr in out]
    return select_cases(out, sim.cases)


def _anchored(traj: Trajectory, point: np.ndarray) -> Trajectory:
    return dataclasses.replace(traj, x=traj.x - point, goal=traj.goal - point)


def make_controller(method: Controller, controller: ControllerConfig, network: Any = None) -> Any:
    """A controller of :mod:`idmp.control` from ``conf/controller``; ``network`` for the NN methods."""
    kind = library_kind(method)
    if kind in (ControllerKind.adaptive_nn, ControllerKind.incremental_nn):  # gains of controller.nn
        gains = dataclasses.asdict(controller.nn)
        n_lattice = gains.pop("n_lattice")  # the fixed lattice's size, not a gain
        extra = {"n_lattice": n_lattice} if kind is ControllerKind.adaptive_nn else {}
        envelope = dataclasses.asdict(controller.envelope)
        return make_library_controller(kind, envelope=envelope, gains=gains, network=network, **extra)
    # pd and computed_torque: the gains section named after the law
    return make_library_controller(kind, **dataclasses.asdict(getattr(controller, kind.value)))


def _arrays(res: Any, goal: np.ndarray, gain: float, every: int) -> dict[str, np.ndarray]:
    """A run's arrays, with the recording's copy at ``sim.record_hz`` (every ``every``-th step)."""
    arrays = {name: getattr(res, name) for name in runs.RUN_ARRAYS}
    return {**arrays, **runs.view_arrays(arrays, every), "goal": goal, "force_gain": np.array(gain)}


@dataclass
class Done:
    """One executed run, as a worker hands it back."""

    entry: RunEntry
    timing: dict[str, float]
    message: str
    network: Any  # the controller's network after the run (None without one)


def _execute_one(
    ctx: StageContext,
    fp: FittedPlan,
    scene: Any,
    method: Controller,
    model: Any,
    network: Any,
    commanded: CommandedPlan,
) -> Any:
    sim, traj = ctx.cfg.sim, fp.traj
    try:
        return execute(
            traj.t,
            traj.x,
            scene=scene,
            controller=make_controller(method, fp.controller, network),
            placement=make_placement(sim),
            dt=sim.dt,
            progress=ctx.progress and ctx.jobs == 1,
            model=model,
            envelope=Envelope(**dataclasses.asdict(fp.controller.envelope)),
            q0_offset=np.asarray(sim.q0_offset),
            tau_max=sim.tau_max,
            stop_on_violation=sim.stop_on_violation,
            max_error=sim.max_error,
            check_every=sim.check_every,
            solver_iterations=sim.solver_iterations,
            commanded=commanded,
        )
    except UnreachableError as err:  # the resampled plan left the workspace between samples
        raise UnreachableTargetError(f"simulate: case {traj.case!r}: {err}") from None


def run_group(
    ctx: StageContext,
    plans: list[FittedPlan],
    methods: list[Controller],
    carry: bool,
    initial: dict[str, np.ndarray] | None = None,
) -> list[Done]:
    """Execute every (trajectory, controller) of the group, plan by plan, with the nominal model and the
    plans' ``terms``; ``carry``: each run starts from the network the run before it
    learned (``incremental_nn``, skill to skill), the first from ``initial`` (a stored skill's network,
    as :meth:`idmp.control.IncrementalRBF.state` gave it) if given."""
    sim = ctx.cfg.sim
    model = nominal(sim.model_error, sim.model_seed)
    for fp in plans:
        model.add(fp.key, fp.terms)
    done: list[Done] = []
    carried: Any = None if initial is None else IncrementalRBF.from_state(initial)
    previous: str | None = None if initial is None else STORED
    for fp in plans:
        traj = fp.traj
        planned = commanded(ctx, traj)  # once for all its controllers
        for method in methods:
            scene = make_scene(traj, sim)
            res = _execute_one(ctx, fp, scene, method, model, carried if carry else None, planned)
            # the goal as commanded: on the plane the pen is pressed press_depth into it, as on the path
            goal = scene.command(traj.goal[None])[0]
            flags = {
                "completed": res.completed,
                "diverged": res.diverged,
                "violated": res.violated,
                "collisions": res.collisions,
                "has_obstacle": traj.n_blocks is not None,
            }
            name = runs.run_file(traj.case, method.value)
            arrays = _arrays(res, goal, scene.estimate_gain, sim_views.record_every(sim))
            runs.save_run(ctx.out / name, arrays, flags)
            network = res.network
            entry = RunEntry(
                case=traj.case,
                skill=traj.skill,
                controller=method,
                file=name,
                scene=SceneKind.plane if traj.n_blocks is None else SceneKind.obstacle,
                n_blocks=traj.n_blocks,
                target_index=traj.target_index,
                goal=traj.goal.tolist(),
                samples=int(len(res.t)),
                completed=res.completed,
                diverged=res.diverged,
                violated=res.violated,
                collisions=int(res.collisions),
                centres=network.n_centres if network is not None else 0,
                reused_from=previous if carry and carried is not None else None,
                time_scale=fp.scale,
                peak_torque=fp.demand.peak,
                pen_bound=fp.controller.pen_bound,
            )
            message = (
                f"{traj.case} {method.value}: {len(res.t)} steps, RMSE "
                f"{res.metrics.get('cartesian_rmse_plan', float('nan')) * 1e3:.3f} mm, "
                f"{'violated the envelope' if res.violated else 'inside the envelope'}"
                f"{'' if res.completed else (', DIVERGED' if res.diverged else ', stopped early')}"
                f"{f', {fp.scale:g} x slower than planned' if fp.scale != 1.0 else ''}, "
                f"{res.wall_time:.2f} s (RTF {res.rtf:.1f})"
            )
            timing = {"wall_s": res.wall_time, "rtf": res.rtf}
            done.append(Done(entry, timing, message, network if carry else None))
            if carry:
                carried = network
        previous = traj.case
    return done


def run(ctx: StageContext) -> list[Path]:
    sim = ctx.cfg.sim
    methods = ctx.cfg.controller.methods
    for m in methods:
        make_controller(m, ctx.cfg.controller)  # inconsistent gains fail before any work
    trajs, warnings = trajectories(ctx) if sim.enabled else ([], [])
    for warning in warnings:
        log.warning("simulate: %s", warning)
    log.info(
        "simulate: %d trajectories x %d controllers (%s)",
        len(trajs),
        len(methods),
        ", ".join(m.value for m in methods),
    )
    check_reachable(trajs, sim)
    started = time.perf_counter()
    # Independent groups: incremental_nn's chain over every trajectory (its network is carried from
    # one to the next) first, so it starts at once, then every trajectory's other controllers.
    chained = [m for m in methods if m is Controller.incremental_nn]
    others = [m for m in methods if m is not Controller.incremental_nn]
    # The nominal model's terms of each plan, computed once (they cost more than a run) for all groups,
    # and the torque each plan asks for, checked before anything runs.
    plans = map_ordered(
        fit_plan,
        [(ctx, traj) for traj in trajs],
        jobs=ctx.jobs,
        desc="simulate: plan terms",
        unit="plan",
        enabled=ctx.progress,
    )
    check_torques(plans, sim)
    for fp in plans:
        if fp.scale != 1.0:
            log.info(
                "simulate: %s: executed %g times slower than planned (nominal torque %.3g -> %.3g N m, "
                "budget %.3g N m)",
                fp.traj.case,
                fp.scale,
                fp.demand.peak * fp.scale**2,
                fp.demand.peak,
                fp.demand.budget,
            )
    initial = models.load_stored_network(ctx.input("fit_dmp"))
    if initial is not None:
        log.info(
            "simulate: incremental_nn starts from the stored skill's network (%d centres)",
            len(initial["centres"]),
        )
    groups = ([(ctx, plans, chained, True, initial)] if chained and plans else []) + (
        [(ctx, [fp], others, False) for fp in plans] if others else []
    )
    results = map_ordered(
        run_group, groups, jobs=ctx.jobs, desc="simulate", unit="group", enabled=ctx.progress
    )
    chain = results[0] if chained and trajs else []
    rest = iter(results[1:] if chained and trajs else results)
    by_run: dict[tuple[str, str], Done] = {(d.entry.case, d.entry.controller): d for d in chain}
    for group in rest:
        by_run.update({(d.entry.case, d.entry.controller): d for d in group})
    ordered = [by_run[(traj.case, m.value)] for traj in trajs for m in methods]
    for d in ordered:
        log.info("simulate: %s", d.message)
    outputs = [ctx.out / d.entry.file for d in ordered]
    if chain:
        state = chain[-1].network.state()
        outputs.append(artifacts.write_with(ctx.out / runs.NETWORK, lambda tmp: np.savez(tmp, **state)))
    outputs.append(
        runs.save_summary(ctx.out, [m.value for m in methods], [d.entry for d in ordered], warnings)
    )
    timings: dict[str, dict[str, float]] = {f"{d.entry.case}/{d.entry.controller}": d.timing for d in ordered}
    timings["total_s"] = {"wall_s": time.perf_counter() - started}
    outputs.append(artifacts.save_json(ctx.out / runs.TIMINGS, timings))
    log.info("simulate: %d runs in %.1f s", len(ordered), time.perf_counter() - started)
    return outputs


def record(rec: rr.RecordingStream, stage_dir: Path, cfg: StageConfig) -> None:
    """``/sim/<case>/...``: every executed run (:func:`pipeline.stages.simulate.rerun_tab.record`)."""
    sim_views.record(rec, stage_dir, cfg.sim, ROOT)


def views(stage_dir: Path, cfg: StageConfig) -> rrb.Container | rrb.View:
    """One sub-tab per executed trajectory (:func:`pipeline.stages.simulate.rerun_tab.views`)."""
    return sim_views.views(stage_dir, cfg.sim, ROOT)
