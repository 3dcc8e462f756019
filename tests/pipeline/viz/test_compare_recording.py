"""``compare.rrd`` of a real (small) sweep, read back with rerun's own reader: every variant of the sweep
under its own subtree named by its overrides, with its rollouts, score bars and growth series; the
blueprint's tabs overlaying them; one colour per variant in every view."""

from __future__ import annotations

from pathlib import Path

import pytest
import rerun as rr
import rerun.chunk as rrc

from pipeline.contracts import rollouts
from pipeline.contracts.scores import CHARTED
from pipeline.tools import compare
from pipeline.viz.compare_recording import COMPARE_RRD, OPENING_TIMELINE, ROOT, SUMMARY
from tests._rrd_helpers import blueprint as _blueprint
from tests._rrd_helpers import views as _views
from tests.conftest import Pipeline, small_overrides

pytestmark = pytest.mark.slow

INCREMENTS = (1, 3)
KERNELS = (5, 10)
CASES = ("Angle", "A")


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory, data_root: Path) -> Path:
    """A 2 x 2 sweep of the small config (seconds), compared."""
    tmp = tmp_path_factory.mktemp("compare_recording")
    out = tmp / "sweep"
    Pipeline(tmp / "runs", small_overrides(data_root))(
        f"idmp.max_increments={','.join(map(str, INCREMENTS))}",
        f"dmp.n_kernels={','.join(map(str, KERNELS))}",
        f"hydra.sweep.dir={out}",
        multirun=True,
    )
    assert compare.main([str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def chunks(sweep: Path) -> dict[str, list[rrc.Chunk]]:
    out: dict[str, list] = {}
    for chunk in rrc.RrdReader(sweep / COMPARE_RRD).stream().collect().stream():
        out.setdefault(chunk.entity_path, []).append(chunk)
    return out


def _names(sweep: Path) -> dict[Path, str]:
    return compare.variant_names(sweep, *compare.variants(sweep))


def _root(name: str) -> str:
    return f"{ROOT}/{rr.escape_entity_path_part(name)}"


def test_every_variant_has_its_named_subtree(sweep: Path, chunks: dict) -> None:
    names = _names(sweep)
    assert set(names.values()) == {
        f"dmp.n_kernels={k},idmp.max_increments={m}" for k in KERNELS for m in INCREMENTS
    }
    below = {e.split("/")[2] for e in chunks if e.startswith(ROOT + "/")}
    assert below == {rr.escape_entity_path_part(n) for n in names.values()}  # every variant, no other
    for run_dir, name in names.items():
        root = _root(name)
        for case in CASES:
            for leaf in ("target", "idmp", "dmp"):  # the final rollouts, static
                (chunk,) = chunks[f"{root}/rollouts/{case}/{leaf}"]
                assert chunk.is_static
        grown = {r.case: r for r in rollouts.load(run_dir / "grow_idmp") if r.grown}
        for case in CASES:
            series = chunks[f"{root}/growth/{case}/idmp"]
            temporal = [c for c in series if not c.is_static]
            # e of every transition state m = 0..M, on `increment`
            assert sum(c.num_rows for c in temporal) == len(grown[case].errors)
            assert all(tuple(c.timeline_names) == (OPENING_TIMELINE,) for c in temporal)
            names_logged = [
                v
                for c in series
                for k, v in c.to_record_batch().to_pydict().items()
                if k.endswith("SeriesLines:names")
            ]
            assert names_logged == [[[f"{name} idmp"]]]  # the series is named by its variant
        for metric in CHARTED:
            for method in ("dmp", "dmp_plus", "idmp", "dmp_equal_params"):
                (chunk,) = chunks[f"{root}/scores/{metric}/{method}"]
                assert chunk.is_static
    # simulated controllers share rmse_m, not the charted metrics: no bars of theirs
    assert not any(e.endswith(("/pd", "/incremental_nn")) for e in chunks)
    assert chunks[SUMMARY][0].is_static


def test_bars_are_the_mean_over_cases_in_the_variants_colour(sweep: Path, chunks: dict) -> None:
    df, swept = compare.collect(sweep)
    table = compare.summary(df, swept, "mse_mm2")
    colours = {}
    for name in _names(sweep).values():
        params = dict(item.split("=") for item in name.split(","))
        (chunk,) = chunks[f"{_root(name)}/scores/mse_mm2/idmp"]
        batch = chunk.to_record_batch().to_pydict()
        (values,) = [v for k, v in batch.items() if k.endswith("BarChart:values")]
        expected = table.loc[(int(params["dmp.n_kernels"]), int(params["idmp.max_increments"])), "idmp"]
        assert values[0][0]["buffer"] == pytest.approx([expected])
        (colour,) = [v for k, v in batch.items() if k.endswith("BarChart:color")]
        (strip,) = chunks[f"{_root(name)}/rollouts/Angle/idmp"]
        (strip_colour,) = [v for k, v in strip.to_record_batch().to_pydict().items() if k.endswith(":colors")]
        (series,) = [c for c in chunks[f"{_root(name)}/growth/A/idmp"] if c.is_static]
        (line_colour,) = [v for k, v in series.to_record_batch().to_pydict().items() if k.endswith(":colors")]
        assert colour[0] == strip_colour[0] == line_colour[0]  # one colour per variant, in every view
        colours[name] = colour[0][0]
    assert len(set(colours.values())) == len(colours)


def test_blueprint_overlays_the_variants_in_tabs(sweep: Path) -> None:
    path = sweep / COMPARE_RRD
    (store,) = rrc.RrdReader(path).recordings()
    assert store.recording_id == str(path)
    bp = _blueprint(path)
    assert bp["/time_panel"]["TimePanelBlueprint:timeline"] == OPENING_TIMELINE
    tabs = {c.get("ContainerBlueprint:display_name") for c in bp.values()}
    assert {"rollouts", "scores", "growth"} <= tabs
    views = _views(bp)
    assert ("TextDocument", "summary", SUMMARY) in views
    by_class: dict[str, list[str]] = {}
    for cls, name, _ in views:
        by_class.setdefault(cls, []).append(name)
    assert sorted(n.split(":")[0] for n in by_class["3D"]) == sorted(CASES)  # one view per case
    assert sorted(n.split(":")[0] for n in by_class["TimeSeries"]) == sorted(CASES)
    assert sorted(n.split(":")[0] for n in by_class["BarChart"]) == sorted(CHARTED)
    # each overlay view's contents name every variant's subtree
    queries = [c["ViewContents:query"] for c in bp.values() if "ViewContents:query" in c]
    overlays = [q for q in queries if isinstance(q, list)]
    assert len(overlays) == 2 * len(CASES) + len(CHARTED)
    for q in overlays:
        assert {line.split("/")[2] for line in q} == {
            rr.escape_entity_path_part(n) for n in _names(sweep).values()
        }


def test_recording_is_optional_and_atomic(sweep: Path, tmp_path: Path) -> None:
    out = tmp_path / "elsewhere"
    assert compare.main([str(sweep), "--out", str(out), "--no-recording"]) == 0
    assert (out / "compare.csv").exists() and not (out / COMPARE_RRD).exists()
    assert not list(sweep.glob(f".{COMPARE_RRD}.tmp-*"))  # no temporary file left beside it
