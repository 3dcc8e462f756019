"""The registry of stages, in the order they run: the one list the CLI, the run directory, the
recording and ``dvc.yaml`` are derived from.

Each stage module (``pipeline/stages/<name>.py``) provides

``ROOT``
    its entity root in the recording;
``run(ctx) -> list[Path]``
    read the artifacts of the stages it ``needs`` through :mod:`pipeline.contracts`, call the library,
    write its own artifacts into ``ctx.out`` atomically, and return their paths;
``record(rec, stage_dir, cfg)`` and ``views(stage_dir, cfg)``
    log those artifacts to the rerun recording, and the blueprint tab that shows them.

A stage's ``sections`` (the config sections it reads), its ``needs`` and its code define its cache key
(:func:`pipeline.runtime.rundir.stage_keys`).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from omegaconf import DictConfig

from pipeline.contracts.stage import StageContext
from pipeline.runtime.rundir import RunDir, StageSpec
from pipeline.stages import align, fit_dmp, grow_idmp, ingest, report, score, simulate
from pipeline.viz.recording import Part

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Stage:
    """A stage: its bookkeeping spec, its module, and the files DVC watches besides its code."""

    spec: StageSpec
    module: ModuleType
    #: DVC dependencies besides the stage's code and its needs' outputs (the logs ``ingest`` reads).
    data_deps: tuple[str, ...] = ()
    #: Whether the stage runs its cases in the worker processes
    # (:func:`pipeline.runtime.parallel.map_ordered`);
    #: a stage that does not can itself run in one (:func:`pipeline.app.execute`).
    uses_workers: bool = False

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def root(self) -> str:
        return self.module.ROOT

    def part(self, stage_dir: Path, cfg: DictConfig) -> Part:
        """What the complete stage contributes to the recording."""
        return Part(
            lambda rec: self.module.record(rec, stage_dir, cfg), self.module.views(stage_dir, cfg), self.root
        )


def _stage(module: ModuleType, needs: tuple[str, ...], sections: tuple[str, ...], **extra) -> Stage:
    name = module.__name__.rsplit(".", 1)[1]
    return Stage(StageSpec(name, needs, sections, module=module.__name__), module, **extra)


#: Every stage, in run order; "all" in ``stage=`` means this whole sequence.
STAGES: tuple[Stage, ...] = (
    _stage(ingest, (), ("data",), data_deps=("data/lasa", "data/letters", "data/obstacle")),
    _stage(align, ("ingest",), ("align", "exp", "skills")),
    _stage(fit_dmp, ("align",), ("dmp", "skills")),
    _stage(grow_idmp, ("align", "fit_dmp"), ("idmp",), uses_workers=True),
    _stage(simulate, ("align", "fit_dmp", "grow_idmp"), ("controller", "sim"), uses_workers=True),
    _stage(score, ("align", "fit_dmp", "grow_idmp", "simulate"), (), uses_workers=True),
    _stage(report, ("align", "fit_dmp", "grow_idmp", "simulate", "score"), ("exp",)),
)
NAMES: tuple[str, ...] = tuple(s.name for s in STAGES)
BY_NAME = {s.name: s for s in STAGES}


def specs() -> list[StageSpec]:
    return [s.spec for s in STAGES]


def select(stage: str | Sequence[str]) -> list[str]:
    """Normalise the ``stage`` field ("all", a name, or a list of names) to names in run order."""
    wanted = [stage] if isinstance(stage, str) else [str(s) for s in stage]
    if "all" in wanted:
        return list(NAMES)
    unknown = [s for s in wanted if s not in NAMES]
    if unknown:
        raise ValueError(
            f"unknown stage(s) {unknown}: choose from all, {', '.join(NAMES)} "
            "(e.g. 'stage=[fit_dmp,grow_idmp]')"
        )
    if not wanted:
        raise ValueError("stage=[] names no stage")
    return [s for s in NAMES if s in wanted]


def run_named_stage(name: str, run_dir: RunDir, cfg: DictConfig, progress: bool, jobs: int = 1) -> list[Path]:
    """:func:`run_stage` of the stage called ``name`` (what a worker process is handed: a name pickles,
    a module does not)."""
    return run_stage(BY_NAME[name], run_dir, cfg, progress, jobs)


def run_stage(stage: Stage, run_dir: RunDir, cfg: DictConfig, progress: bool, jobs: int = 1) -> list[Path]:
    """Run one stage inside ``run_dir``: invalidate, compute, and mark complete last."""
    started = time.time()
    # Only the declared needs: reading anything else is a bug the KeyError shows.
    inputs = {n: run_dir.stage_dir(n) for n in stage.spec.needs}
    out = run_dir.begin(stage.name)
    if inputs:
        log.info("%s: reading the artifacts of %s in %s", stage.name, ", ".join(inputs), run_dir.path)
    outputs = stage.module.run(StageContext(stage.name, cfg, out, inputs, progress, jobs))
    run_dir.finish(stage.name, started, outputs)
    names = [str(p.relative_to(out)) for p in outputs]
    listed = ", ".join(names) if len(names) <= 6 else f"{', '.join(names[:3])}, ... ({len(names)} files)"
    log.info("%s: wrote %s into %s in %.2f s", stage.name, listed or "nothing", out, time.time() - started)
    return outputs
