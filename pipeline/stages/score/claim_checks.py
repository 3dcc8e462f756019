"""The experiments' checks of the paper's claims (:mod:`pipeline.contracts.claims`), computed from the
stage artifacts (no simulation needed), as score rows.

The ``score`` stage is their only caller: it puts the rows into ``scores.csv``, where the report
reads them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from idmp import metrics
from pipeline.contracts import blends, rollouts
from pipeline.contracts import plan as plan_contract
from pipeline.contracts.blends import Blend
from pipeline.contracts.obstacle import obstacle_skills
from pipeline.contracts.plan import Kind
from pipeline.contracts.rollouts import Method, Rollout
from pipeline.contracts.runs import target_case
from pipeline.contracts.scores import Score
from pipeline.geometry.obstacle import OBSTACLE, Box, ObstacleTask
from pipeline.processing.model_factory import generalise


def mse(a: np.ndarray, b: np.ndarray) -> float:
    """Mean squared Euclidean error of two paths, sample by sample (as :func:`idmp.metrics.mse` and
    ``scores.csv``'s ``mse_mm2``); paths of different lengths are compared on normalised time."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        b = resample(b, len(a))
    return metrics.mse(a, b)


def resample(x: np.ndarray, n: int) -> np.ndarray:
    """``x`` (T, d) linearly resampled to ``n`` samples on normalised time."""
    u, v = np.linspace(0.0, 1.0, len(x)), np.linspace(0.0, 1.0, n)
    return np.column_stack([np.interp(v, u, x[:, k]) for k in range(x.shape[1])])


def mse_ratios(
    experiment: str, base_demo: np.ndarray, grown: Sequence[Rollout], base_rollouts: Sequence[Rollout]
) -> list[Score]:
    """``mse_ratio_pct`` and ``mse_ratio_base_pct`` of every grown style."""
    start = {r.case: r for r in base_rollouts}
    out = []
    for r in grown:
        mse_grown = mse(r.y, r.target)
        ratio = 100.0 * mse_grown / mse(base_demo, r.target)
        out.append(
            Score(experiment=experiment, case=r.case, method=r.label, metric="mse_ratio_pct", value=ratio)
        )
        if r.case in start:
            ratio = 100.0 * mse_grown / mse(start[r.case].y, r.target)
            out.append(
                Score(
                    experiment=experiment,
                    case=r.case,
                    method=r.label,
                    metric="mse_ratio_base_pct",
                    value=ratio,
                )
            )
    return out


def interp_step_ratio(paths: Sequence[np.ndarray]) -> float:
    """Largest jump between neighbouring blends over the mean jump (end-to-end distance / steps).

    A jump is the largest point-wise Euclidean distance between two paths.  Since a DMP rollout is
    affine in (theta, x0, g) for fixed tau, and (30) blends those linearly, an exact blend gives 1;
    tau is blended too, which bends the path slightly when the styles' durations differ.
    """
    paths = [np.asarray(p, float) for p in paths]
    jump = lambda a, b: float(np.max(np.linalg.norm(a - b, axis=1)))  # noqa: E731
    ends = jump(paths[0], paths[-1])
    steps = [jump(a, b) for a, b in zip(paths, paths[1:])]
    if ends == 0.0:
        return 1.0 if max(steps) == 0.0 else float("inf")
    return max(steps) / (ends / (len(paths) - 1))


def interpolation_checks(experiment: str, blend_list: Sequence[Blend]) -> list[Score]:
    """``max_interp_step_ratio`` per style pair (case ``<a>-<b>``)."""
    out = []
    for (a, b), rs in blends.by_pair(blend_list).items():
        if len(rs) < 3 or float(rs[0].alpha) != 0.0 or float(rs[-1].alpha) != 1.0:
            continue  # the check needs both end styles and at least two steps
        ratio = interp_step_ratio([r.y for r in rs])
        out.append(
            Score(
                experiment=experiment,
                case=blends.pair_case(a, b),
                method=Method.idmp.value,
                metric="max_interp_step_ratio",
                value=ratio,
            )
        )
    return out


def box_distance(points: np.ndarray, box: Box) -> np.ndarray:
    """Signed distance of points (T, 3) to an axis-aligned box: > 0 outside, < 0 inside."""
    lo, hi = np.asarray(box.lo), np.asarray(box.hi)
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    q = np.abs(np.asarray(points, float) - centre) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(np.max(q, axis=1), 0.0)
    return outside + inside


def clearance(points: np.ndarray, boxes: Sequence[Box]) -> float:
    """Smallest signed distance of a path to a set of boxes, metres."""
    return float(min(np.min(box_distance(points, b)) for b in boxes))


def plan_checks(
    experiment: str, case: str, method: str, plans: np.ndarray, h: int, task: ObstacleTask = OBSTACLE
) -> list[Score]:
    """Clearance, collision and goal error of the planned paths to the nine targets (one row each, case
    ``<case>_t<k>``, k = 0..8 by y, as ``simulate`` names them) and their worst case over the targets
    (case ``<case>``)."""
    boxes = task.boxes(h)
    out: list[Score] = []
    worst = {"plan_min_clearance_m": np.inf, "plan_collisions": 0.0, "plan_goal_error_m": 0.0}
    for k, (plan, g) in enumerate(zip(plans, task.targets())):
        c = clearance(plan, boxes)
        values = {
            "plan_min_clearance_m": c,
            "plan_collisions": float(c < 0.0),
            "plan_goal_error_m": float(np.linalg.norm(plan[-1] - g)),
        }
        out += [
            Score(experiment=experiment, case=target_case(case, k), method=method, metric=m, value=v)
            for m, v in values.items()
        ]
        worst = {
            "plan_min_clearance_m": min(worst["plan_min_clearance_m"], c),
            "plan_collisions": worst["plan_collisions"] + values["plan_collisions"],
            "plan_goal_error_m": max(worst["plan_goal_error_m"], values["plan_goal_error_m"]),
        }
    out += [
        Score(experiment=experiment, case=case, method=method, metric=m, value=float(v))
        for m, v in worst.items()
    ]
    return out


def from_artifacts(experiment: str, inputs: Mapping[str, Path]) -> list[Score]:
    """Every check of the experiment, from the artifacts of ``align``, ``fit_dmp`` and ``grow_idmp``."""
    aligned = plan_contract.load_aligned(inputs["align"])
    plan = plan_contract.load_plan(inputs["align"])
    grown = rollouts.load(inputs["grow_idmp"], with_history=False)
    if plan.kind is Kind.styles and plan.skill is not None:
        return []  # a session of a stored skill has not the base's demonstration the ratios compare to
    if plan.kind is Kind.styles:
        fitted = rollouts.load(inputs["fit_dmp"])
        base_demo = aligned[plan.tasks[0].base[0]].x
        styles = [r for r in grown if r.method is Method.idmp]
        bases = [r for r in fitted if r.method is Method.dmp_base]
        return mse_ratios(experiment, base_demo, styles, bases) + interpolation_checks(
            experiment, blends.load(inputs["grow_idmp"])
        )
    if plan.kind is Kind.transfer:
        rows: list[Score] = []
        for s in obstacle_skills(plan, aligned, grown):
            plans = generalise(s.load(inputs), s.t, s.start, OBSTACLE.targets())
            rows += plan_checks(experiment, s.name, s.method, plans, s.n_blocks)
        return rows
    return []
