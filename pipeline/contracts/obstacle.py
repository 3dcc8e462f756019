"""Experiment 3's checked skills: which models are generalised to the nine targets and checked
against the obstacle, and under which names ``scores.csv`` holds their checks.

The ``score`` stage checks them (:mod:`pipeline.stages.score.claim_checks`), the report shows and
draws the same ones.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.contracts import models
from pipeline.contracts.plan import Plan
from pipeline.contracts.rollouts import Method, Rollout, method_label
from pipeline.processing.preprocess import AlignedDemo


@dataclass(frozen=True, kw_only=True)
class ObstacleSkill:
    """A skill generalised to the nine targets.

    Attributes
    ----------
    name, method : str
        Its case and method in ``scores.csv``.
    stage : str
        The stage whose model index holds it: ``fit_dmp`` (the base DMP) or ``grow_idmp``.
    case, placement : str
        Its key in that index.
    n_blocks : int
        The obstacle height it is checked against.
    t : ndarray, shape (T,)
    start : ndarray, shape (d,)
        The time grid it is rolled out on and the start every generalised plan leaves from.
    """

    name: str
    method: str
    stage: str
    case: str
    placement: str | None
    n_blocks: int
    t: np.ndarray
    start: np.ndarray

    def load(self, inputs: Mapping[str, Path]) -> Any:
        """The model, from the artifacts of its stage."""
        return models.load_model(inputs[self.stage], self.case, self.placement)


def obstacle_skills(
    plan: Plan, aligned: Mapping[str, AlignedDemo], grown: Sequence[Rollout]
) -> list[ObstacleSkill]:
    """The base DMP (when its demonstrations cross a known obstacle height) and every grown IDMP whose
    target crosses one, in that order."""
    task0 = plan.tasks[0]
    out = []
    if task0.base_n_blocks is not None:  # the 1-block DMP the growth starts from, generalised likewise
        first = aligned[task0.base[0]]
        out.append(
            ObstacleSkill(
                name=task0.base_name,
                method=method_label(Method.dmp_base),
                stage="fit_dmp",
                case=task0.case,
                placement=None,
                n_blocks=task0.base_n_blocks,
                t=first.t,
                start=first.x[0],
            )
        )
    heights = {t.case: t.n_blocks for t in plan.tasks}
    for r in grown:
        h = heights.get(r.case)
        if r.method is Method.idmp and h is not None:
            out.append(
                ObstacleSkill(
                    name=r.case,
                    method=r.label,
                    stage="grow_idmp",
                    case=r.case,
                    placement=r.placement,
                    n_blocks=h,
                    t=r.t,
                    start=r.target[0],
                )
            )
    return out
