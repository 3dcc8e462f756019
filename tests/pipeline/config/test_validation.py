"""Values out of range are refused when the configuration is composed, naming the key, the value and
the range; a library parameter error inside a stage is an ``error:`` line with exit 2, a bug is not."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, OmegaConf

import idmp
from idmp.control import AdaptiveNNController, Envelope, IncrementalRBF, NNGains
from pipeline import app, registry
from pipeline.app import ConfigError
from pipeline.config import METHOD_SECTIONS
from pipeline.config import validation as config_checks
from pipeline.config.validation import rules, schema_fields, validate
from pipeline.runtime import errors
from tests.conftest import PY, REPO, env, small_overrides


def _compose(*overrides: str) -> DictConfig:
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def _plain(cfg: DictConfig) -> DictConfig:
    """``cfg`` without its schema, so that any value can be put in (as a params file could)."""
    return OmegaConf.create(OmegaConf.to_container(cfg, resolve=True, enum_to_str=True))


#: One out-of-range value of every checked key: each rule's own example, so a new ranged field is tried here
#: with no edit of this file.
BAD: dict[str, Any] = {key: rule.bad for key, rule in rules().items()}

#: Fields of the method sections that have no range rule, and why (a bool needs none).
NOT_RANGED = {
    "data.files": "paths: pipeline.logs.sources refuses one that does not exist, naming it",
    "data.topics.pose": "topic names: the reader refuses a missing one, listing the topics there are",
    "data.topics.button": "topic names (null: no button)",
    "data.topics.wrench": "topic names (null: none)",
    "data.topics.joints": "topic names (null: none)",
    "data.frame": "a TF frame name: the reader refuses one no message has, listing the frames",
    "exp.name": "free text: names the run directory",
    "exp.base": "case names: make_plan refuses one ingest did not find",
    "exp.targets": "case names: make_plan refuses one ingest did not find",
    "sim.cases": "case names: the simulate stage warns about one that matches nothing",
}


def test_every_field_of_the_method_sections_has_a_rule() -> None:
    unranged = {
        key
        for key, _, kind in schema_fields()
        if key.split(".")[0] in METHOD_SECTIONS and kind is not bool and key not in rules()
    }
    assert sorted(unranged - NOT_RANGED.keys()) == [], (
        "give these fields a rule (pipeline.runtime.ranges.ranged), or say in NOT_RANGED why they need none"
    )
    assert sorted(NOT_RANGED.keys() - unranged) == [], "these NOT_RANGED keys have a rule, or are gone"


def test_every_ranged_field_is_a_key_of_the_composed_config() -> None:
    cfg = _compose("experiment=obstacle")
    assert [key for key in rules() if OmegaConf.select(cfg, key, default=KeyError) is KeyError] == []


@pytest.mark.parametrize("key", sorted(rules()))
def test_every_checked_key_refuses_an_out_of_range_value(key: str) -> None:
    cfg = _plain(_compose("experiment=obstacle"))
    OmegaConf.update(cfg, key, BAD[key], force_add=False)
    with pytest.raises(ConfigError) as info:
        validate(cfg)
    message = str(info.value)  # this key's own refusal alone, not a relation's
    assert message.startswith(f"{key} = ") and message.endswith(f": expected {rules()[key].expected}"), (
        message
    )


@pytest.mark.parametrize("experiment", sorted(p.stem for p in (REPO / "conf" / "experiment").glob("*.yaml")))
def test_every_preset_is_valid(experiment: str) -> None:
    validate(_compose(f"experiment={experiment}"))


def test_the_committed_params_yaml_is_valid() -> None:
    validate(app.load_params(_compose(), str(REPO / "params.yaml")))


@pytest.mark.parametrize(
    "override, message",
    [
        ("align.cutoff_hz=-5", "align.cutoff_hz = -5: expected > 0 Hz"),
        ("align.n_samples=0", "align.n_samples = 0: expected auto or an integer >= 3"),
        ("align.n_samples=many", "align.n_samples = many: expected auto or an integer >= 3"),
        ("align.savgol_order=20", "align.savgol_order = 20: expected < align.savgol_window (15)"),
        ("align.filter_order=-2", "align.filter_order = -2: expected an integer >= 1"),
        ("sim.model_error=5", "sim.model_error = 5: expected in [0, 1)"),
        ("idmp.max_increments=-1", "idmp.max_increments = -1: expected auto or an integer >= 0"),
        ("dmp.n_kernels=0", "dmp.n_kernels = 0: expected auto or an integer >= 1"),
        # a size takes the word auto, so a word is a string to Hydra and refused by its range
        ("dmp.n_kernels=abc", "dmp.n_kernels = abc: expected auto or an integer >= 1"),
        ("dmp.K=stiff", "dmp.K = stiff: expected auto or "),
        ("align.savgol_window=14", "align.savgol_window = 14: expected an odd integer >= 1"),
        ("align.derivative=euler", "align.derivative = euler: expected one of savgol, spline"),
        ("exp.n_kernels=[5,5]", "exp.n_kernels = [5, 5]: expected a list, each an integer >= 1, without"),
    ],
)
def test_bad_values_name_the_key_the_value_and_the_range(override: str, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        validate(_compose(override))
    assert str(info.value).startswith(message)


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["align.n_samples=4"], "align.n_samples = 4: expected an integer >= 5 (the Savitzky-Golay window"),
        (["align.savgol_order=15"], "align.savgol_order = 15: expected < align.savgol_window (15)"),
        (
            ["controller.nn.Lambda=2", "controller.envelope.kappa=2"],
            "controller.nn.Lambda = 2: expected > controller.envelope.kappa (2 1/s)",
        ),
        (
            ["controller.envelope.v0=0.001"],
            "controller.envelope.v0 = 0.001: expected >= controller.envelope.vinf (0.005 rad)",
        ),
    ],
)
def test_relations_between_keys(overrides: list[str], message: str) -> None:
    with pytest.raises(ConfigError) as info:
        validate(_compose(*overrides))
    assert str(info.value).startswith(message)
    validate(_compose("align.n_samples=5", "align.derivative=savgol"))
    validate(_compose("align.n_samples=3", "align.derivative=spline"))


def test_a_relation_reads_only_ranged_keys() -> None:
    # it is skipped while one of them is out of range, so it may take their types for granted
    assert [k for relation in config_checks.RELATIONS for k in relation.keys if k not in rules()] == []


def test_a_relation_is_silent_while_one_of_its_keys_is_refused() -> None:
    with pytest.raises(ConfigError) as info:
        validate(_compose("align.savgol_window=2"))  # the order, 3, is not below it either
    assert str(info.value) == "align.savgol_window = 2: expected an odd integer >= 1"


def test_several_bad_values_are_listed_together() -> None:
    with pytest.raises(ConfigError) as info:
        validate(_compose("align.cutoff_hz=-5", "sim.model_error=5"))
    lines = str(info.value).splitlines()
    assert lines[0] == "invalid values:"
    assert [s.strip() for s in lines[1:]] == [
        "align.cutoff_hz = -5: expected > 0 Hz",
        "sim.model_error = 5: expected in [0, 1)",
    ]


# -- the ranges the library checks itself are the library's ------------------------------------------

_T = np.linspace(0.0, 1.0, 50)
_DMP = idmp.DMP(5).fit(_T, np.column_stack([_T, _T**2]))

#: Each key the library checks, and the library call that checks it.
LIBRARY = {
    "dmp.n_kernels": lambda v: idmp.DMP(n_kernels=v),
    "dmp.K": lambda v: idmp.DMP(K=v),
    "dmp.D": lambda v: idmp.DMP(D=v),
    "dmp.o": lambda v: idmp.DMP(o=v),
    "dmp.placement": lambda v: idmp.DMP(placement=v),
    "dmp.overlap": lambda v: idmp.DMP(overlap=v),
    "dmp.scaling": lambda v: idmp.DMP(scaling=v),
    "dmp.truncation": lambda v: idmp.DMPPlus(truncation=v),
    "idmp.max_increments": lambda v: idmp.IDMP(_DMP, max_increments=v),
    "idmp.tol": lambda v: idmp.IDMP(_DMP, tol=v),
    "idmp.zeta": lambda v: idmp.IDMP(_DMP, zeta=v),
    "idmp.feature_scale": lambda v: idmp.IDMP(_DMP, feature_scale=v),
    "controller.envelope.v0": lambda v: Envelope(v0=v),
    "controller.envelope.vinf": lambda v: Envelope(vinf=v),
    "controller.envelope.kappa": lambda v: Envelope(kappa=v),
    "controller.envelope.k1": lambda v: Envelope(k1=v),
    "controller.envelope.k2": lambda v: Envelope(k2=v),
    "controller.nn.Lambda": lambda v: AdaptiveNNController(Envelope(), NNGains(Lambda=v)),
    "controller.nn.widths": lambda v: IncrementalRBF(v, 3),
}
#: A value just inside each library-checked range: both the library and validate accept it.
INSIDE = {
    "dmp.n_kernels": 1,
    "dmp.K": 1e-9,
    "dmp.D": 1e-9,
    "dmp.o": 1e-9,
    "dmp.placement": "random",
    "dmp.overlap": 0.999,
    "dmp.scaling": "none",
    "dmp.truncation": 1e-9,
    "idmp.max_increments": 0,
    "idmp.tol": 1e-12,
    "idmp.zeta": "softplus",
    "idmp.feature_scale": 1e-9,
    "controller.envelope.v0": 0.005,
    "controller.envelope.vinf": 0.02,
    "controller.envelope.kappa": 0.0,
    "controller.envelope.k1": 1e-9,
    "controller.envelope.k2": 1e-9,
    "controller.nn.Lambda": 2.001,
    "controller.nn.widths": [1e-9] * 6,
}


@pytest.mark.parametrize("key", sorted(LIBRARY))
def test_the_library_refuses_what_validate_refuses(key: str) -> None:
    with pytest.raises(idmp.ParameterError):
        LIBRARY[key](BAD[key])
    LIBRARY[key](INSIDE[key])
    cfg = _plain(_compose())
    OmegaConf.update(cfg, key, BAD[key])
    with pytest.raises(ConfigError, match=f"^{key} = "):
        validate(cfg)
    OmegaConf.update(cfg, key, INSIDE[key])
    validate(cfg)


# -- the command line ---------------------------------------------------------------------------------


def _run(tmp_path: Path, *args: str, code: str | None = None) -> subprocess.CompletedProcess:
    head = [PY, "-c", code] if code else [PY, "-m", "pipeline"]
    return subprocess.run(
        [*head, f"run_root={tmp_path}", "progress=false", "record=false", *args],
        cwd=REPO,
        env=env(),
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_cli_refuses_a_value_out_of_range_with_exit_2(tmp_path: Path) -> None:
    proc = _run(tmp_path, "align.cutoff_hz=-5")
    assert proc.returncode == 2, proc.stderr
    assert "error: align.cutoff_hz = -5: expected > 0 Hz" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not list(tmp_path.rglob("done.json"))  # before any stage ran


def test_cli_validates_a_params_file(tmp_path: Path) -> None:
    params = OmegaConf.load(REPO / "params.yaml")
    params.sim.model_error = 5.0
    path = tmp_path / "params.yaml"
    OmegaConf.save(params, path)
    proc = _run(tmp_path, f"params_file={path}")
    assert proc.returncode == 2, proc.stderr
    assert "error: sim.model_error = 5: expected in [0, 1)" in proc.stderr and "Traceback" not in proc.stderr


#: ``python -m pipeline`` with validation switched off: what a library check that validation missed does.
UNVALIDATED = (
    "import sys, runpy; import pipeline.config.validation as c; c.validate = lambda cfg: None; "
    "sys.argv[0] = 'pipeline'; runpy.run_module('pipeline', run_name='__main__')"
)


def test_a_library_parameter_error_in_a_stage_is_an_error_line(tmp_path: Path, data_root: Path) -> None:
    proc = _run(
        tmp_path,
        *small_overrides(data_root),
        "dmp.n_kernels=0",
        "stage=[ingest,align,fit_dmp]",
        code=UNVALIDATED,
    )
    assert proc.returncode == 2, proc.stderr
    assert "error: fit_dmp: n_kernels must be an integer >= 1, got 0" in proc.stderr
    assert "Traceback" not in proc.stderr


def _in_process(tmp_path: Path, data_root: Path, monkeypatch: pytest.MonkeyPatch, error: Exception) -> None:
    def failing(stage: registry.Stage, *args: Any, **kwargs: Any) -> list[Path]:
        raise error

    monkeypatch.setattr(registry, "run_stage", failing)
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[*small_overrides(data_root), "record=false", "stage=ingest"])
    app.execute(cfg, tmp_path / "run", "run", [])


def test_only_the_librarys_parameter_errors_become_config_errors(
    tmp_path: Path, data_root: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(ConfigError, match=r"^ingest: overlap must lie in \(0, 1\), got 2$"):
        _in_process(
            tmp_path, data_root, monkeypatch, idmp.ParameterError("overlap must lie in (0, 1), got 2")
        )
    with pytest.raises(ValueError, match="a bug") as info:  # a bug keeps its traceback
        _in_process(tmp_path, data_root, monkeypatch, ValueError("a bug"))
    assert not isinstance(info.value, ConfigError)


def test_config_error_is_one_class_wherever_it_is_imported() -> None:
    assert ConfigError is errors.ConfigError and config_checks.ConfigError is errors.ConfigError
    assert issubclass(errors.ConfigError, ValueError)
