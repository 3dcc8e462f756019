"""The configuration: every preset composes against the typed schema, bad input is refused by Hydra,
run-directory names and stage keys behave, and params.yaml (DVC's composed copy) matches conf/."""

from __future__ import annotations

import re
import subprocess

import pytest
import yaml
from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

import idmp
import pipeline.config as config
from pipeline import registry
from pipeline.contracts.plan import Kind
from pipeline.runtime import rundir
from tests.conftest import PY, REPO, env

EXPERIMENTS = ("quick", "accuracy", "letters", "obstacle")


def _compose(*overrides: str):
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_every_experiment_composes(experiment: str) -> None:
    cfg = _compose(f"experiment={experiment}")
    assert cfg.exp.name == experiment
    assert OmegaConf.get_type(cfg.dmp) is config.DMPConfig
    assert cfg.dmp.n_kernels > 0 and cfg.idmp.max_increments >= 0
    assert registry.select(cfg.stage) == list(registry.NAMES)


def test_presets_say_what_the_paper_did() -> None:
    letters, obstacle = _compose("experiment=letters"), _compose("experiment=obstacle")
    assert (letters.exp.kind, list(letters.exp.base), sorted(letters.exp.targets)) == (
        Kind.styles,
        ["a"],
        ["k", "l", "w", "z"],
    )
    assert (obstacle.exp.kind, list(obstacle.exp.targets)) == (Kind.transfer, ["blocks_2", "blocks_3"])
    assert obstacle.dmp.scaling != idmp.Scaling.diagonal  # g_z = x0_z on the obstacle's base plane
    assert _compose().exp.name == "quick"


def test_user_keys_for_their_own_bags() -> None:
    cfg = _compose(
        "data=bags",
        "data.files=recordings/*.mcap",
        "data.topics.pose=/phantom/pose",
        "data.topics.button=/phantom/button",
        "data.topics.wrench=/phantom/wrench",
        "data.topics.joints=/phantom/joint_states",
        "data.button_field=grey_button",
    )
    assert cfg.data.files == "recordings/*.mcap" and cfg.data.topics.joints == "/phantom/joint_states"
    assert cfg.data.button_field == "grey_button"


@pytest.mark.parametrize(
    "override, message",
    [
        ("dmp.n_kernal=5", "n_kernal"),
        ("idmp.zeta=tanh", "tanh"),
        ("dmp.o=fast", "fast"),
    ],
)
def test_bad_overrides_are_refused_by_hydra(override: str, message: str) -> None:
    with pytest.raises(ConfigCompositionException) as info:
        _compose(override)
    assert message in str(info.value) or message in str(info.value.__cause__)


def test_cli_refuses_a_typo_with_hydras_message() -> None:
    proc = subprocess.run(
        [PY, "-m", "pipeline", "dmp.n_kernal=5"], cwd=REPO, env=env(), capture_output=True, text=True
    )
    assert proc.returncode != 0
    assert "Could not override 'dmp.n_kernal'" in proc.stderr
    assert "Key 'n_kernal' not in 'DMPConfig'" in proc.stderr


def test_stage_selection() -> None:
    assert registry.select("all") == list(registry.NAMES)
    assert registry.select(["grow_idmp", "fit_dmp"]) == ["fit_dmp", "grow_idmp"]  # run order, not typed order
    with pytest.raises(ValueError, match="unknown stage"):
        registry.select("fit")


def test_variant_names_are_stable_and_safe() -> None:
    assert rundir.variant_name("") == "default"
    name = rundir.variant_name("data.files=recordings/*.mcap,dmp.n_kernels=5")
    assert "/" not in name and "*" not in name and "dmp.n_kernels=5" in name
    long = rundir.variant_name("x=" + "a" * 300)
    assert len(long) <= 80 and long == rundir.variant_name("x=" + "a" * 300)
    assert long != rundir.variant_name("x=" + "a" * 299)


def test_a_data_files_override_is_named_by_the_files_stems_and_a_short_hash() -> None:
    bag = "data.files=[/long/path/to/geomagic1_2016-11-29-21-49-47.bag]"
    name = rundir.variant_name(bag)
    assert re.fullmatch(r"data\.files=geomagic1_2016-11-29-21-49-47-[0-9a-f]{6}", name), name
    assert name == rundir.variant_name(bag)  # the same config, the same directory
    # the same stem in another folder is another recording: another directory
    other = rundir.variant_name("data.files=[/elsewhere/geomagic1_2016-11-29-21-49-47.bag]")
    assert other != name and other.startswith("data.files=geomagic1_2016-11-29-21-49-47-")
    # several files: their stems joined, then the hash; the other overrides as before
    two = rundir.variant_name("data.files=[/d/day1/session.mcap,/d/day2/tuesday.db3],dmp.n_kernels=5")
    assert re.fullmatch(r"data\.files=session\+tuesday-[0-9a-f]{6},dmp\.n_kernels=5", two), two
    # many files: the stems are truncated, the hash tells the lists apart, the name stays short
    many = [f"/data/letters/{c * 8}.mcap" for c in "abcdefghij"]
    names = {rundir.variant_name(f"data.files=[{','.join(files)}]") for files in (many, many[:-1])}
    assert len(names) == 2 and all(
        len(n) <= 80 and n.startswith("data.files=aaaaaaaa+bbbbbbbb+") for n in names
    )
    # a glob or a folder is named by its folder
    assert re.fullmatch(
        r"data\.files=recordings-[0-9a-f]{6}", rundir.variant_name("data.files=recordings/*.mcap")
    )
    assert re.fullmatch(
        r"data\.files=recordings-[0-9a-f]{6}", rundir.variant_name("data.files=[recordings/]")
    )


def test_stage_keys_follow_the_sections_a_stage_reads() -> None:
    specs = registry.specs()
    base = rundir.stage_keys(_compose(), specs)
    grown = rundir.stage_keys(_compose("idmp.max_increments=7"), specs)
    assert base["fit_dmp"] == grown["fit_dmp"]  # so stage=grow_idmp idmp...=7 can adopt fit_dmp
    assert base["grow_idmp"] != grown["grow_idmp"] and base["score"] != grown["score"]
    kernels = rundir.stage_keys(_compose("dmp.n_kernels=7"), specs)
    assert kernels["align"] == base["align"] and kernels["fit_dmp"] != base["fit_dmp"]


def test_params_yaml_is_the_composed_config() -> None:
    """DVC reads params.yaml; `dvc repro` does not recompose, so it must not drift from conf/."""
    on_disk = yaml.safe_load((REPO / "params.yaml").read_text())
    cfg = _compose()
    OmegaConf.resolve(cfg)
    assert on_disk == yaml.safe_load(OmegaConf.to_yaml(cfg)), (
        "regenerate: python -m pipeline.config params.yaml"
    )


@pytest.mark.parametrize(
    "launcher, target",
    [
        ("joblib", "JoblibLauncher"),
        ("ray", "RayLauncher"),
        ("slurm", "SlurmLauncher"),
        ("submitit_local", "LocalLauncher"),
    ],
)
def test_launcher_configs_compose(launcher: str, target: str) -> None:
    """Ray's plugin lives in the extra `ray` (its own env): its config composes without it."""
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[f"hydra/launcher={launcher}"], return_hydra_config=True)
    assert cfg.hydra.launcher._target_.endswith(target)


def test_run_dirs_of_single_runs_and_sweeps() -> None:
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["dmp.n_kernels=5", "stage=fit_dmp"], return_hydra_config=True)
    # conf/config.yaml takes its exclusions from rundir (what pipeline.tools.compare calls "not a parameter")
    assert list(cfg.hydra.job.config.override_dirname.exclude_keys) == list(rundir.NON_RESULT_KEYS)
    assert rundir.resolve_run_dir(None, "runs", "quick", "dmp.n_kernels=5") == "runs/quick/dmp.n_kernels=5"
    assert rundir.resolve_run_dir("runs/dvc", "runs", "quick", "x=1") == "runs/dvc"


def test_registry_order_is_the_documented_sequence() -> None:
    assert [s.name for s in registry.STAGES] == list(registry.NAMES)
    assert [s.root for s in registry.STAGES] == [
        "/ingest",
        "/align",
        "/dmp",
        "/idmp",
        "/sim",
        "/score",
        "/report",
    ]
