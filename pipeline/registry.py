"""The registry of stages, in the order they run: the one list the CLI, the run directory, the
recording and ``dvc.yaml`` are derived from.

Each stage module (``pipeline/stages/<name>``) is a :class:`~pipeline.contracts.stage.StageModule`,
checked when :data:`STAGES` is built:

``ROOT``
    its entity root in the recording;
``run(ctx) -> list[Path]``
    read the artifacts of the stages it ``needs`` through :mod:`pipeline.contracts`, call the library,
    write its own artifacts into ``ctx.out`` atomically, and return their paths;
``record(rec, stage_dir, cfg)`` and ``views(stage_dir, cfg)``
    log those artifacts to the rerun recording, and the blueprint tab that shows them.

``ctx.cfg`` and the ``cfg`` of ``record`` and ``views`` hold the typed sections (the dataclasses of
:mod:`pipeline.config.schema`) of exactly the ``sections`` the stage declares; reading another one is an
:class:`~pipeline.contracts.stage.UndeclaredSectionError`.  Those sections, its ``needs`` and its code
define its cache key (:func:`pipeline.runtime.rundir.stage_keys`).
"""

from __future__ import annotations

import dataclasses
import logging
import time
import typing
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pipeline import config
from pipeline.contracts.stage import StageConfig, StageContext, StageModule, missing_members
from pipeline.runtime.rundir import RunDir, StageSpec
from pipeline.stages import align, fit_dmp, grow_idmp, ingest, report, score, simulate
from pipeline.viz.recording import Part

log = logging.getLogger(__name__)


def _section_types() -> dict[str, type]:
    """Every section of the configuration (a field of :class:`pipeline.config.Config` whose type is a
    dataclass: ``sim`` -> :class:`pipeline.config.SimConfig`), by name."""
    hints = typing.get_type_hints(config.Config)
    return {
        f.name: hints[f.name]
        for f in dataclasses.fields(config.Config)
        if dataclasses.is_dataclass(hints[f.name])
    }


#: The configuration's sections and their schema dataclasses.
SECTION_TYPES: dict[str, type] = _section_types()


def typed_section(cfg: DictConfig, section: str) -> Any:
    """Section ``section`` of ``cfg`` as its schema dataclass (enums as enums, floats as floats)."""
    schema = SECTION_TYPES[section]
    node = cfg.get(section)
    if OmegaConf.get_type(node) is not schema:  # a test's partial config: completed by the schema
        node = OmegaConf.structured(schema) if node is None else OmegaConf.merge(schema, node)
    return OmegaConf.to_object(node)


class StageInterfaceError(TypeError):
    """A stage module lacks a member of :class:`~pipeline.contracts.stage.StageModule`."""


@dataclass(frozen=True)
class Stage:
    """A stage: its bookkeeping spec, its module, and the files DVC watches besides its code."""

    spec: StageSpec
    module: StageModule
    #: DVC dependencies besides the stage's code and its needs' outputs (the logs ``ingest`` reads).
    data_deps: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def root(self) -> str:
        return self.module.ROOT

    def config(self, cfg: DictConfig) -> StageConfig:
        """The typed sections of ``cfg`` this stage declares, and no other."""
        return StageConfig(self.name, {s: typed_section(cfg, s) for s in self.spec.sections}, SECTION_TYPES)

    def part(self, stage_dir: Path, cfg: DictConfig) -> Part:
        """What the complete stage contributes to the recording."""
        view = self.config(cfg)
        return Part(
            lambda rec: self.module.record(rec, stage_dir, view),
            self.module.views(stage_dir, view),
            self.root,
        )


def declare(
    module: ModuleType, needs: tuple[str, ...], sections: tuple[str, ...], data_deps: tuple[str, ...] = ()
) -> Stage:
    """The stage of ``module``: it ``needs`` those stages' artifacts and reads those config ``sections``.

    Raises
    ------
    StageInterfaceError
        If ``module`` is not a :class:`~pipeline.contracts.stage.StageModule` (naming what it lacks).
    ValueError
        If a section is not one of the configuration's.
    """
    missing = missing_members(module)  # what isinstance does not tell: the names, and callability
    if missing or not isinstance(module, StageModule):
        raise StageInterfaceError(
            f"stage module {module.__name__} lacks {', '.join(missing)} of the stage "
            "interface (pipeline.contracts.stage.StageModule: ROOT, run, record, views)"
        )
    unknown = [s for s in sections if s not in SECTION_TYPES]
    if unknown:
        raise ValueError(
            f"stage module {module.__name__} declares {unknown}, not sections of the configuration "
            f"({', '.join(SECTION_TYPES)})"
        )
    name = module.__name__.rsplit(".", 1)[1]
    return Stage(StageSpec(name, needs, sections, module=module.__name__), module, data_deps)


#: Every stage, in run order; "all" in ``stage=`` means this whole sequence.  Each declares exactly the
#: config sections it (its run, record and views) reads: tests/pipeline/test_registry.py holds it to that.
STAGES: tuple[Stage, ...] = (
    declare(ingest, (), ("data",), data_deps=("data/lasa", "data/letters", "data/obstacle")),
    declare(align, ("ingest",), ("align", "exp", "skills")),
    declare(fit_dmp, ("align",), ("dmp", "skills")),
    declare(grow_idmp, ("align", "fit_dmp"), ("dmp", "exp", "idmp")),
    declare(simulate, ("align", "fit_dmp", "grow_idmp"), ("controller", "sim")),
    declare(score, ("align", "fit_dmp", "grow_idmp", "simulate"), ("exp", "sim")),
    # report.md shows the method's whole configuration (pipeline.report.build.config_section)
    declare(
        report, ("align", "fit_dmp", "grow_idmp", "simulate", "score"), (*config.METHOD_SECTIONS, "skills")
    ),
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


def run_stage(stage: Stage, run_dir: RunDir, cfg: DictConfig, progress: bool, jobs: int = 1) -> list[Path]:
    """Run one stage inside ``run_dir``: invalidate, compute, and mark complete last."""
    started = time.time()
    # Only the declared needs: reading anything else is a bug the KeyError shows.
    inputs = {n: run_dir.stage_dir(n) for n in stage.spec.needs}
    out = run_dir.begin(stage.name)
    if inputs:
        log.info("%s: reading the artifacts of %s in %s", stage.name, ", ".join(inputs), run_dir.path)
    outputs = stage.module.run(StageContext(stage.name, stage.config(cfg), out, inputs, progress, jobs))
    run_dir.finish(stage.name, started, outputs)
    names = [str(p.relative_to(out)) for p in outputs]
    listed = ", ".join(names) if len(names) <= 6 else f"{', '.join(names[:3])}, ... ({len(names)} files)"
    log.info("%s: wrote %s into %s in %.2f s", stage.name, listed or "nothing", out, time.time() - started)
    return outputs
