"""Experiment 3 (``kind=transfer``): skills grown from the 1-block demonstrations over taller obstacles.

The table shows the plan checks the ``score`` stage computed (``plan_min_clearance_m``,
``plan_collisions``, ``plan_goal_error_m``: the worst over the nine targets, the skill's row of
``scores.csv``) for the base DMP and every grown skill.  Figure 8 (a, b) draws the growth, Figures 8c/8d
each grown skill generalised to the nine targets by g: those plans are rolled out here again, to be
drawn (:func:`pipeline.processing.model_factory.generalise`, the call the checks make), not to be checked.

Obstacle heights are the plan's (``Task.n_blocks``, ``Task.base_n_blocks``); the executed paths are
matched to their skill and target by the runs' ``skill`` and ``target_index``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.contracts.claims import PLAN_METRICS
from pipeline.contracts.obstacle import ObstacleSkill
from pipeline.contracts.plan import AlignedDemo, Plan
from pipeline.contracts.rollouts import Method, Rollout
from pipeline.contracts.runs import PAPER_CONTROLLER
from pipeline.contracts.scores import Score, pivot
from pipeline.figures import obstacle_growth, obstacle_targets
from pipeline.geometry.obstacle import OBSTACLE
from pipeline.processing.model_factory import generalise
from pipeline.report.markdown import Section, md_table
from pipeline.report.simulation import Executed

PLAN_HEADER = (
    "skill",
    "method",
    "blocks",
    "plan min clearance (mm)",
    f"plans in collision (of {OBSTACLE.n_targets})",
    "plan max goal error (mm)",
)


def plan_rows(skills: Sequence[ObstacleSkill], scores: Sequence[Score]) -> list[list]:
    """One row per checked skill: skill, method, blocks and its worst plan check, in mm."""
    checks = {m: pivot(scores, m) for m in PLAN_METRICS}
    value = lambda m, s: checks[m].get(s.name, {}).get(s.method, float("nan"))  # noqa: E731
    return [
        [
            s.name,
            s.method,
            str(s.n_blocks),
            value("plan_min_clearance_m", s) * 1e3,
            value("plan_collisions", s),
            value("plan_goal_error_m", s) * 1e3,
        ]
        for s in skills
    ]


def _note(clearance_mm: float, collisions: float) -> str:
    """The plan check in a figure title (or that ``scores.csv`` lacks it)."""
    if np.isnan(clearance_mm) or np.isnan(collisions):
        return "plan: not checked"
    return (
        f"plan: min clearance {clearance_mm:.2f} mm, {int(collisions)} of {OBSTACLE.n_targets} plans "
        "enter a box"
    )


def section(
    plan: Plan,
    aligned: Mapping[str, AlignedDemo],
    grown: Sequence[Rollout],
    scores: Sequence[Score],
    skills: Sequence[ObstacleSkill],
    base: Any,
    models: Mapping[str, Any],
    executed: Sequence[Executed],
    out: Path,
) -> Section:
    """The experiment-3 section and its figures (written into ``out``).

    Parameters
    ----------
    plan : Plan
        The tasks, with their obstacle heights; the first names the base demonstrations.
    aligned : mapping of demo id to AlignedDemo
        At least the base demonstrations.
    grown : sequence of Rollout
        ``grow_idmp``'s rollouts, with their transition states.
    scores : sequence of Score
        ``scores.csv``, with the plan checks' rows.
    base : model
        The base DMP (Figure 8a).
    skills : sequence of ObstacleSkill
        The checked skills (:func:`pipeline.contracts.obstacle.obstacle_skills`).
    models : mapping of skill name to model
        The grown skills to generalise to the nine targets (Figures 8c/8d).
    executed : sequence of (RunEntry, ndarray)
        The pen paths of the paper's controller's runs (empty: not simulated).
    """
    task0 = plan.tasks[0]
    heights = {t.case: t.n_blocks for t in plan.tasks}
    idmp_rows = [r for r in grown if r.method is Method.idmp]
    table = plan_rows(skills, scores)
    parts = [f"## Experiment 3: obstacles of 1-3 blocks ({len(idmp_rows)} grown skill(s))", ""]
    parts += [
        "Each skill is generalised to the nine targets by changing g (start: its demonstration's start).  "
        "The *plan* is the kinematic rollout, checked against the obstacle's boxes of that height (pen tip "
        "as a point; clearance < 0 means the plan enters a box):",
        "",
        md_table(PLAN_HEADER, table),
    ]
    figures = []
    demos = [aligned[k].x for k in task0.base]
    base_path = np.asarray(base.rollout(aligned[task0.base[0]].t))
    histories = {r.case: r.history for r in idmp_rows if r.history is not None}
    shown = [task0.base_n_blocks, *(heights.get(c) for c in histories)]
    boxes = {h: OBSTACLE.boxes(h) for h in sorted({h for h in shown if h is not None})}
    figures.append(obstacle_growth.figure(demos, base_path, histories, boxes, out / "fig8ab_growth.png"))
    parts += ["", "![Figure 8 a, b](fig8ab_growth.png)"]
    parts += [
        "",
        "The first increment already makes almost all of the change (see *Growth*: e(1)/e(0)), so "
        "the thin lines of m = 1..M-1 lie close to the final skill.",
    ]

    paper = PAPER_CONTROLLER.value
    notes = {row[0]: _note(row[3], row[4]) for row in table}
    drawn_skills, drawn = {}, {}
    for r in idmp_rows:
        h = heights.get(r.case)
        if h is None or r.case not in histories or r.case not in models:
            continue
        plans = generalise(models[r.case], r.t, r.target[0], OBSTACLE.targets())
        drawn_skills[r.case] = (r.y, plans, OBSTACLE.boxes(h))
        mine = [(e, x) for e, x in executed if e.skill == r.case and e.controller == paper]
        mine.sort(key=lambda run: -1 if run[0].target_index is None else run[0].target_index)
        drawn[r.case] = [x for _, x in mine]
    if drawn_skills:
        figures.append(
            obstacle_targets.figure(
                drawn_skills, OBSTACLE.targets(), out / "fig8cd_targets.png", notes=notes, executed=drawn
            )
        )
        what = (
            f"; black dotted: executed under `{paper}` in simulation"
            if any(drawn.values())
            else "; not simulated"
        )
        parts += [
            "",
            f"Figures 8c/8d: green the learned skill, red the nine generalised plans{what}.",
            "",
            "![Figure 8 c, d](fig8cd_targets.png)",
        ]
    return Section("\n".join(parts), figures)
