"""The registry's stages: each is a checked stage module, receives the typed config sections it declares
and no other (in ``run``, ``record`` and ``views``), and declares exactly the sections it reads."""

from __future__ import annotations

import types
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from pipeline import config, registry
from pipeline.contracts.stage import StageConfig, StageContext, StageModule, UndeclaredSectionError
from pipeline.runtime.rundir import RunDir
from tests.conftest import InProcess


def _run_reading_sim(ctx: StageContext) -> list[Path]:
    return [Path(str(ctx.cfg.sim.dt))]


def _record_reading_sim(rec: object, stage_dir: Path, cfg: StageConfig) -> None:
    assert cfg.sim.dt > 0


def _views_reading_sim(stage_dir: Path, cfg: StageConfig) -> None:
    assert cfg.sim.dt > 0


def _stage_module(name: str = "tests.stages.fake", **override: object) -> types.ModuleType:
    """A module with every member of the stage interface (``override`` replaces some)."""
    module = types.ModuleType(name)
    members = {
        "ROOT": "/fake",
        "run": lambda ctx: [],
        "record": lambda rec, stage_dir, cfg: None,
        "views": lambda stage_dir, cfg: None,
    }
    for key, value in {**members, **override}.items():
        setattr(module, key, value)
    return module


def test_a_stage_that_reads_an_undeclared_section_fails_naming_stage_section_and_declared(
    tmp_path: Path,
) -> None:
    stage = registry.declare(_stage_module(run=_run_reading_sim), (), ("exp", "dmp"))
    cfg = OmegaConf.structured(config.Config)
    rd = RunDir(tmp_path, [stage.spec], {"fake": "key"})
    with pytest.raises(UndeclaredSectionError) as info:
        registry.run_stage(stage, rd, cfg, progress=False)
    assert str(info.value).startswith(
        "stage 'fake' read config section 'sim', which it does not declare (it declares ['exp', 'dmp'])"
    )
    assert not isinstance(info.value, AttributeError)  # no getattr(..., default) or hasattr hides it


def test_record_and_views_get_the_same_restricted_view(tmp_path: Path) -> None:
    cfg = OmegaConf.structured(config.Config)
    for member, reading in (("record", _record_reading_sim), ("views", _views_reading_sim)):
        stage = registry.declare(_stage_module(**{member: reading}), (), ("exp",))
        with pytest.raises(UndeclaredSectionError, match="stage 'fake' read config section 'sim'"):
            stage.part(tmp_path, cfg).record(None)  # views are built with the part, record when logged


def test_a_stage_gets_its_sections_as_the_schema_dataclasses() -> None:
    cfg = OmegaConf.merge(OmegaConf.structured(config.Config), {"sim": {"scene": "obstacle", "dt": 0.002}})
    view = registry.BY_NAME["simulate"].config(cfg)
    assert view.declared == ("controller", "sim")
    assert isinstance(view.sim, config.SimConfig) and isinstance(view.controller, config.ControllerConfig)
    assert view.sim.scene is config.SceneKind.obstacle and view.sim.dt == 0.002
    assert view.read == {"sim", "controller"}
    with pytest.raises(AttributeError, match="the configuration has no section 'simm'"):
        _ = view.simm  # a misspelt name is no section at all


def test_a_partial_config_of_a_test_is_completed_by_the_schema() -> None:
    view = registry.BY_NAME["score"].config(OmegaConf.create({"exp": {"name": "mine"}}))
    assert view.exp.name == "mine" and view.exp.kind is config.ExperimentConfig().kind
    assert view.sim == config.SimConfig()


def test_every_stage_module_is_a_stage_module() -> None:
    assert all(isinstance(stage.module, StageModule) for stage in registry.STAGES)


@pytest.mark.parametrize("member", ["ROOT", "run", "record", "views"])
def test_a_stage_module_lacking_a_member_is_refused_naming_module_and_member(member: str) -> None:
    module = _stage_module("tests.stages.incomplete")
    delattr(module, member)
    with pytest.raises(
        registry.StageInterfaceError, match=f"stage module tests.stages.incomplete lacks {member} "
    ):
        registry.declare(module, (), ())


def test_a_stage_member_that_is_not_callable_is_refused() -> None:
    with pytest.raises(registry.StageInterfaceError, match="tests.stages.fake lacks views "):
        registry.declare(_stage_module(views="not a function"), (), ())


def test_a_stage_declaring_no_section_of_the_configuration_is_refused() -> None:
    with pytest.raises(ValueError, match=r"declares \['simulation'\], not sections of the configuration"):
        registry.declare(_stage_module(), (), ("simulation",))


@pytest.mark.slow
def test_every_stage_declares_exactly_the_sections_it_reads(
    inprocess: InProcess, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The quick experiment's stages, run, recorded and shown: the sections each read (in its run,
    record and views together) are the sections it declares -- so its cache key covers all it reads."""
    made: dict[str, list[StageConfig]] = {}
    typed = registry.Stage.config

    def kept(stage: registry.Stage, cfg: object) -> StageConfig:
        view = typed(stage, cfg)
        made.setdefault(stage.name, []).append(view)
        return view

    monkeypatch.setattr(registry.Stage, "config", kept)
    # One process (jobs=1), so that what the stages read is read here, where it is kept.
    inprocess("sections", "stage=all", "record=true", "jobs=1")
    assert set(made) == set(registry.NAMES)
    for stage in registry.STAGES:
        read = set().union(*(view.read for view in made[stage.name]))
        assert read == set(stage.spec.sections), stage.name
