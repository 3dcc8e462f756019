"""The three experiments of the paper as presets: they compose, and small runs give what the paper's
claims are checked on (experiment 1's methods for both kernel placements and the equal-parameter DMP;
experiment 2's style and interpolation checks).  Small: one shape, 200 samples, no simulation."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from tests.conftest import REPO, InProcess

PRESETS = {
    "quick": ("self", []),
    "accuracy": ("self", [5, 20]),
    "letters": ("styles", []),
    "obstacle": ("transfer", []),
}


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_each_preset_composes(name: str) -> None:
    from hydra import compose, initialize_config_dir

    import pipeline.config  # noqa: F401  (the schema)

    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[f"experiment={name}"])
    kind, counts = PRESETS[name]
    assert cfg.exp.name == name and cfg.exp.kind.value == kind
    assert list(cfg.exp.n_kernels) == counts
    if name == "accuracy":
        assert list(cfg.exp.placements) == ["time", "random"]
        assert list(cfg.exp.dmp_plus_solvers) == ["local", "global"]
        assert "data/letters/A.mcap" in list(cfg.data.files)


def test_a_small_accuracy_run_has_both_placements_and_the_equal_parameter_dmp(
    tmp_path: Path, data_root: Path
) -> None:
    run = InProcess(
        tmp_path / "runs",
        [
            "experiment=accuracy",
            f"data.files=[{data_root}/letters/A.mcap]",
            "align.n_samples=200",
            "exp.n_kernels=[5,8]",
            "idmp.max_increments=3",
            "sim.enabled=false",
        ],
    )
    run_dir = run("default", "stage=all")
    rows = _rows(run_dir / "scores.csv")
    methods = {r["method"] for r in rows}
    expected = {
        "dmp",
        "dmp_random",
        "dmp_plus",
        "dmp_plus_random",
        "dmp_plus_global",
        "dmp_plus_global_random",
        "idmp",
        "idmp_random",
        "dmp_equal_params",
        "dmp_equal_params_random",
    }
    assert expected <= methods
    assert {r["case"] for r in rows} == {"A.k5", "A.k8"}
    params = {(r["case"], r["method"]): float(r["value"]) for r in rows if r["metric"] == "n_params"}
    # The equal-parameter control has 2 n + M weights per dimension, as the grown IDMP.
    assert params[("A.k5", "dmp_equal_params")] == params[("A.k5", "idmp")] == 2 * 5 + 3
    assert params[("A.k8", "dmp_equal_params_random")] == 2 * 8 + 3
    # Random and even placement are different models (else the comparison is empty).
    mse = {(r["case"], r["method"]): float(r["value"]) for r in rows if r["metric"] == "mse_mm2"}
    assert mse[("A.k5", "dmp")] != mse[("A.k5", "dmp_random")]
    report = (run_dir / "report.md").read_text()
    assert "IDMP < DMP+ < DMP" in report and "fig3_accuracy_random.png" in report


def test_a_small_letters_run_passes_the_style_and_interpolation_checks(
    tmp_path: Path, data_root: Path
) -> None:
    run = InProcess(
        tmp_path / "runs",
        [
            "experiment=letters",
            f"data.files=[{data_root}/letters/*.mcap]",
            "align.n_samples=200",
            "idmp.max_increments=30",
            "sim.enabled=false",
        ],
    )
    run_dir = run("default", "stage=all")
    checks = _rows(run_dir / "scores.csv")
    ratios = {r["case"]: float(r["value"]) for r in checks if r["metric"] == "mse_ratio_pct"}
    assert set(ratios) == {"w", "z", "k", "l"}
    assert all(v < 1.0 for v in ratios.values()), ratios
    steps = {r["case"]: float(r["value"]) for r in checks if r["metric"] == "max_interp_step_ratio"}
    assert set(steps) == {"w-z", "z-k", "k-l"}
    assert all(1.0 - 1e-6 <= v <= 3.0 for v in steps.values()), steps
    # ... and the checks are in the run's scores.csv too
    published = {(r["case"], r["metric"]) for r in _rows(run_dir / "scores.csv")}
    assert ("w", "mse_ratio_pct") in published and ("w-z", "max_interp_step_ratio") in published
