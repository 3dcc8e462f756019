"""Artifacts of ``align``: clean uniform demonstrations and the experiment as data.

``aligned.npz``
    records of :class:`pipeline.processing.preprocess.AlignedDemo`, keyed by :func:`demo_id`;
``tasks.json``
    the :class:`Plan`: for each case, which demonstrations the base DMP is fitted on and which one is
    the target the skill is grown towards.  The later stages follow the plan and never interpret
    the ``exp`` section themselves.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pipeline.processing.preprocess import AlignedDemo
from pipeline.runtime import artifacts

ALIGNED = "aligned.npz"
TASKS = "tasks.json"


class Kind(enum.StrEnum):
    """What an experiment fits and grows towards.

    self: per case, DMP/DMP+ on one demonstration and IDMP grown towards the same one (experiment 1).
    styles: one DMP on ``exp.base``, one multi-style IDMP towards all ``exp.targets`` (experiment 2).
    transfer: one DMP on ``exp.base``, one single-style IDMP per target (experiment 3).
    """

    self = "self"
    styles = "styles"
    transfer = "transfer"


def demo_id(source: str, index: int) -> str:
    """The key of a demonstration: its case and its index in the log."""
    return f"{source}/{index}"


@dataclass(frozen=True, kw_only=True)
class Task:
    """One case of the experiment.

    Attributes
    ----------
    case : str
        The case's name in ``scores.csv`` (``A``; ``A.k5`` when experiment 1 repeats it per kernel count).
    source : str
        The log's case the target demonstration comes from.
    base : list of str
        :func:`demo_id` of the demonstrations the base DMP is fitted on.
    target : str
        :func:`demo_id` of the demonstration the skill is grown towards.
    base_name : str
        Name of the base model (one file per base, shared by the tasks of one base).
    base_source : str
        The log's case the base demonstrations come from.
    n_kernels : int or None
        Kernel count of this case's DMPs; None: ``dmp.n_kernels``.
    n_blocks : int or None
        Obstacle height (cubes) of the target's scene; None: no obstacle.
    base_n_blocks : int or None
        Obstacle height the base demonstrations cross.
    """

    case: str
    source: str
    base: list[str]
    target: str
    base_name: str
    base_source: str
    n_kernels: int | None = None
    n_blocks: int | None = None
    base_n_blocks: int | None = None


@dataclass(frozen=True, kw_only=True)
class Plan:
    """The experiment as data.

    Attributes
    ----------
    kind : Kind
    tasks : list of Task
    placements : list of str
        Kernel placements every task is fitted with (experiment 1 compares them); empty:
        ``dmp.placement`` alone.
    dmp_plus_solvers : list of str
        DMP+ solvers every task is fitted with.
    skill : str or None
        The stored skill (:mod:`pipeline.skills.store`) this run grows or creates; None: none.
    skill_version : int or None
        The version grown from; None: the run creates the skill (its base DMP becomes ``v1``).
    """

    kind: Kind
    tasks: list[Task]
    placements: list[str] = field(default_factory=list)
    dmp_plus_solvers: list[str] = field(default_factory=lambda: ["local"])
    skill: str | None = None
    skill_version: int | None = None

    @property
    def grows_stored_skill(self) -> bool:
        """Whether the skill grown comes from the store (no base DMP is fitted)."""
        return self.skill is not None and self.skill_version is not None

    @property
    def creates_skill(self) -> bool:
        """Whether this run creates the stored skill (its base DMP is ``v1``)."""
        return self.skill is not None and self.skill_version is None

    @property
    def compares_placements(self) -> bool:
        """Whether method names carry their placement (only a plan that compares placements)."""
        return bool(self.placements)

    def placements_or(self, default: str) -> list[str]:
        """The placements to fit: the plan's, or ``default`` (``dmp.placement``) alone."""
        return list(self.placements) or [str(default)]


def save(out: Path, aligned: dict[str, AlignedDemo], plan: Plan) -> list[Path]:
    records = [artifacts.record_of(a) for a in aligned.values()]
    return [artifacts.save_records(out / ALIGNED, records), artifacts.save_json(out / TASKS, plan)]


def load_aligned(stage_dir: Path) -> dict[str, AlignedDemo]:
    """The aligned demonstrations by :func:`demo_id`."""
    demos = [artifacts.from_record(AlignedDemo, r) for r in artifacts.load_records(stage_dir / ALIGNED)]
    return {demo_id(d.source, d.index): d for d in demos}


def load_plan(stage_dir: Path) -> Plan:
    raw: dict[str, Any] = artifacts.load_json(stage_dir / TASKS)
    tasks = [artifacts.from_record(Task, t) for t in raw["tasks"]]
    return Plan(
        kind=Kind(raw["kind"]),
        tasks=tasks,
        placements=list(raw["placements"]),
        dmp_plus_solvers=list(raw["dmp_plus_solvers"]),
        skill=raw.get("skill"),
        skill_version=raw.get("skill_version"),
    )
