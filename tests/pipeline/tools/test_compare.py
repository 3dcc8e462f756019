"""pipeline.tools.compare on a synthetic sweep: swept parameters found from Hydra's override records,
one tidy CSV, one Markdown table, one PNG, one rerun recording; clean errors for an empty directory
or unknown metric."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import rerun as rr
import rerun.chunk as rrc
import yaml

from pipeline.contracts.scores import COLUMNS
from pipeline.tools import compare
from pipeline.viz import compare_recording
from pipeline.viz.compare_recording import ROOT, SUMMARY


def _variant(sweep: Path, name: str, overrides: list[str], mse: dict[str, float]) -> None:
    d = sweep / "quick" / name
    (d / ".hydra").mkdir(parents=True)
    (d / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump(overrides))
    rows = [
        ("quick", case, method, "mse_mm2", v * k)
        for k, case in enumerate(("Angle", "A"), 1)
        for method, v in mse.items()
    ]
    pd.DataFrame(rows, columns=COLUMNS).to_csv(d / "scores.csv", index=False)
    (d / "score").mkdir()
    pd.DataFrame(rows, columns=COLUMNS).to_csv(
        d / "score" / "scores.csv", index=False
    )  # the stage's copy: ignored


@pytest.fixture
def sweep(tmp_path: Path) -> Path:
    s = tmp_path / "multirun" / "2026-12-13" / "23-59-59"
    for kernels in (5, 20):
        for inc in (10, 30):
            _variant(
                s,
                f"k{kernels}i{inc}",
                ["stage=all", f"dmp.n_kernels={kernels}", f"idmp.max_increments={inc}", "run_root=/x"],
                {"dmp": 1.0 / kernels, "idmp": 1.0 / (kernels * inc)},
            )
    return s


def test_collects_every_variant_with_its_swept_parameters(sweep: Path) -> None:
    df, swept = compare.collect(sweep)
    assert swept == ["dmp.n_kernels", "idmp.max_increments"]  # stage, run_root: not parameters
    assert df["variant"].nunique() == 4 and len(df) == 4 * 2 * 2
    assert df["dmp.n_kernels"].dtype.kind == "i"


def test_writes_csv_markdown_and_png(sweep: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert compare.main([str(sweep), "--metric", "mse_mm2"]) == 0
    out = capsys.readouterr().out
    assert "| dmp.n_kernels | idmp.max_increments | dmp | idmp |" in out
    table = compare.summary(*compare.collect(sweep), "mse_mm2")
    # mean over the two cases (values v and 2 v)
    assert table.loc[(5, 10), "idmp"] == pytest.approx(1.5 / 50)
    assert (sweep / "compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(pd.read_csv(sweep / "compare.csv")) == 16
    assert (sweep / "compare.md").read_text().count("\n|") == 6  # header, separator, 4 variants


def test_clean_errors(tmp_path: Path, sweep: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert compare.main([str(tmp_path / "nothing")]) == 2
    assert "no scores.csv" in capsys.readouterr().err
    assert compare.main([str(sweep), "--metric", "nope"]) == 2
    assert "metric 'nope'" in capsys.readouterr().err


def test_writes_a_recording_with_every_variant(sweep: Path) -> None:
    """Without rollouts (a synthetic sweep) compare.rrd still holds every variant's score bars, named
    by its swept overrides (tests/pipeline/viz/test_compare_recording.py reads one of a real sweep)."""
    files = compare.compare(sweep, "mse_mm2")
    entities = {c.entity_path for c in rrc.RrdReader(files["rrd"]).stream().collect().stream()}
    for kernels in (5, 20):
        for inc in (10, 30):
            name = rr.escape_entity_path_part(f"dmp.n_kernels={kernels},idmp.max_increments={inc}")
            assert {f"{ROOT}/{name}/scores/mse_mm2/{m}" for m in ("dmp", "idmp")} <= entities
    assert SUMMARY in entities


def test_variant_names_fall_back_to_the_directory(tmp_path: Path) -> None:
    a, b, c = (tmp_path / "exp" / n for n in ("a", "b", "c"))
    params = {a: {"x": "1", "y": "2"}, b: {"x": "1", "y": "2"}, c: {"x": "3"}}
    assert compare.variant_names(tmp_path, params, ["x", "y"]) == {a: "exp/a", b: "exp/b", c: "x=3"}
    assert compare.variant_names(a, {a: {}}, []) == {a: "a"}  # a run directory itself: its name


def test_recording_needs_variants(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no variants"):
        compare_recording.write(tmp_path / "compare.rrd", [], "", "compare nothing")
    assert not list(tmp_path.iterdir())
