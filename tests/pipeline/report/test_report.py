"""The ``report`` stage: report.md beside its figures, the scores table in it, the checks read from
``scores.csv``; each section built from small synthetic contract records; and every figure function
writes a readable, non-empty PNG."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.contracts import plan as plan_contract
from pipeline.contracts import rollouts, runs, scores
from pipeline.contracts.blends import Blend
from pipeline.contracts.obstacle import obstacle_skills
from pipeline.contracts.plan import AlignedDemo, Kind, Plan, Task
from pipeline.contracts.report import REPORT, figures
from pipeline.contracts.rollouts import Method, Rollout, method_label
from pipeline.contracts.runs import Controller, RunEntry
from pipeline.contracts.scores import Score
from pipeline.contracts.stage import StageContext
from pipeline.figures import growth
from pipeline.registry import BY_NAME
from pipeline.report import accuracy, build, obstacle, simulation, styles
from pipeline.report.markdown import fmt, md_table, relocate, yes_no
from pipeline.report.provenance import command_line, git_commit, overrides_of
from pipeline.stages import report as report_stage
from tests.conftest import InProcess


def _png_ok(path: Path) -> None:
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 50 and img.shape[1] > 50
    assert float(np.ptp(img[..., :3])) > 0.1  # something is drawn


def _links(markdown: str) -> list[str]:
    return re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", markdown)


def test_report_md_is_in_the_run_dir_with_its_figures_and_the_scores_table(finished_run: Path) -> None:
    md = (finished_run / "report.md").read_text()
    links = _links(md)
    assert links and all(link.startswith("report/") for link in links)
    for link in links:
        _png_ok(finished_run / link)
    # the stage's own copy links to the PNGs beside it
    own = (finished_run / "report" / "report.md").read_text()
    assert all((finished_run / "report" / link).exists() for link in _links(own))
    assert "## Scores" in md and "| case | metric |" in md and "| mse_mm2 |" in md
    assert "composed config" in md and "git `" in md
    assert (finished_run / "report" / "done.json").exists()
    # ... and the figures are in the recording, under /report
    import rerun.chunk as rrc

    chunks = rrc.RrdReader(finished_run / "recording.rrd").stream().collect().stream()
    entities = {str(c.entity_path) for c in chunks}
    assert {f"/report/{Path(link).stem}" for link in links} <= entities


def test_obstacle_report_checks_the_plan_against_the_boxes(tmp_path: Path, data_root: Path) -> None:
    run = InProcess(
        tmp_path / "runs",
        [
            "experiment=obstacle",
            f"data.files=[{data_root}/obstacle/*.mcap]",
            "align.n_samples=200",
            "idmp.max_increments=3",
            "sim.enabled=false",
        ],
    )
    run_dir = run("default", "stage=all")
    for name in ("fig8ab_growth.png", "fig8cd_targets.png", "growth.png"):
        _png_ok(run_dir / "report" / name)
    # the plan checks are rows of the score stage's table; the report keeps no copy of its own
    text = (run_dir / "scores.csv").read_text()
    for case in ("blocks_2", "blocks_3", "blocks_2_t0", "blocks_3_t8"):
        assert f",{case},idmp,plan_min_clearance_m," in text
    assert not (run_dir / "report" / "checks.csv").exists()
    assert "No simulation rows" in (run_dir / "report.md").read_text()


def test_clearance_is_signed_distance_to_the_boxes() -> None:
    from pipeline.geometry.obstacle import Box
    from pipeline.stages.score import claim_checks as checks

    box = Box("b", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    d = checks.box_distance(np.array([[2.0, 0.5, 0.5], [0.5, 0.5, 0.5], [2.0, 2.0, 0.5]]), box)
    assert d == pytest.approx([1.0, -0.5, np.sqrt(2.0)])
    even = [np.zeros((3, 2)) + a for a in np.linspace(0, 1, 6)]
    assert checks.interp_step_ratio(even) == pytest.approx(1.0)
    jumpy = [np.zeros((3, 2)) + a for a in (0.0, 0.0, 0.0, 1.0)]
    assert checks.interp_step_ratio(jumpy) == pytest.approx(3.0)


def test_every_figure_function_writes_a_png(tmp_path: Path) -> None:
    from pipeline.figures import accuracy as accuracy_figure
    from pipeline.figures import accuracy_summary, drawing, interpolation, obstacle_growth, obstacle_targets
    from pipeline.figures import styles as styles_figure
    from pipeline.geometry.obstacle import OBSTACLE

    s = np.linspace(0, 1, 50)
    shape = lambda k: np.column_stack([0.03 * s, 0.02 * np.sin((k + 1) * 3 * s), 0 * s])  # noqa: E731
    hop = np.column_stack([0.12 * s, 0 * s, 0.05 * np.sin(np.pi * s)])
    panels = {5: [("dmp", shape(1), 1.0), ("idmp", shape(0), 0.1)], 20: [("dmp", shape(0), 0.2)]}
    histories = {"w": np.stack([shape(0), shape(1), shape(2)]), "z": np.stack([shape(0), shape(3), shape(3)])}
    blended = {("w", "z"): [(a, shape(2) * (1 - a) + shape(3) * a) for a in (0.0, 0.5, 1.0)]}
    boxes = {1: OBSTACLE.boxes(1), 2: OBSTACLE.boxes(2)}
    files = [
        accuracy_figure.figure({5: shape(0), 20: shape(0)}, panels, tmp_path / "a.png"),
        accuracy_summary.figure({5: {"dmp": [1.0, 2.0, 3.0], "idmp": [0.1, 0.2, 0.3]}}, tmp_path / "b.png"),
        styles_figure.figure(
            shape(0), {"w": shape(2), "z": shape(3)}, histories, tmp_path / "c.png", every=1
        ),
        interpolation.figure(blended, tmp_path / "d.png"),
        drawing.figure({"w": shape(2)}, {"w": shape(2) + 1e-4}, tmp_path / "e.png"),
        obstacle_growth.figure(
            [hop], hop, {"blocks_2": np.stack([hop, hop * 1.1, hop * 1.2])}, boxes, tmp_path / "f.png"
        ),
        obstacle_targets.figure(
            {"blocks_2": (hop, np.stack([hop] * 9), OBSTACLE.boxes(2))},
            OBSTACLE.targets(),
            tmp_path / "g.png",
        ),
        growth.figure({"A": np.array([1.0, 0.5, 0.2])}, tmp_path / "h.png"),
    ]
    for f in files:
        _png_ok(f)


# -- unit tests of the report package on small synthetic contract records ------------------------------
T = np.linspace(0.0, 1.0, 30)


def _path(k: float = 0.0, lift: float = 0.0) -> np.ndarray:
    s = T / T[-1]
    return np.column_stack([0.03 * s, 0.02 * np.sin((k + 1) * 3 * s), lift * np.sin(np.pi * s)])


def _rollout(
    case: str,
    method: Method,
    placement: str = "time",
    solver: str = "local",
    *,
    show_placement: bool = False,
    y: np.ndarray | None = None,
    errors: np.ndarray | None = None,
) -> Rollout:
    """A rollout record as ``fit_dmp``/``grow_idmp`` write it; grown when ``errors`` is given."""
    label = method_label(method, placement, solver, show_placement=show_placement)
    y = _path(1.0) if y is None else y
    grown = errors is not None
    return Rollout(
        case=case,
        method=method,
        label=label,
        t=T,
        y=y,
        target=_path(),
        fit_s=0.1,
        n_params=10,
        placement=placement,
        solver=solver,
        increments=len(errors) - 1 if grown else None,
        errors=errors,
        history=np.stack([_path(1.0), (_path(1.0) + y) / 2, y]) if grown else None,
    )


def _entry(
    case: str, skill: str, controller: str, n_blocks: int | None = None, k: int | None = None
) -> RunEntry:
    return RunEntry(
        case=case,
        skill=skill,
        controller=Controller(controller),
        file=runs.run_file(case, controller),
        scene="obstacle" if n_blocks else "plane",
        n_blocks=n_blocks,
        target_index=k,
        goal=[0.12, 0.0, 0.0],
        samples=100,
        completed=True,
        diverged=False,
        violated=False,
        collisions=0,
        centres=0,
        reused_from=None,
    )


def _score(case: str, method: str, metric: str, value: float) -> Score:
    return Score(experiment="exp", case=case, method=method, metric=metric, value=value)


def test_markdown_helpers() -> None:
    assert fmt(3.0) == "3" and fmt(0.123456) == "0.1235" and fmt(float("nan")) == "–" and fmt(None) == "–"
    assert fmt(np.float64(2.5e-7)) == "2.5e-07" and fmt(2e6) == "2e+06"
    table = md_table(["a", "b"], [["x", 1.0], ["y", float("nan")]])
    assert table.splitlines() == ["| a | b |", "|---|---|", "| x | 1 |", "| y | – |"]
    assert yes_no(True) == "yes" and yes_no(False) == "**no**" and yes_no(None) == "–"


def test_relocate_prefixes_relative_figure_links_only() -> None:
    md = "![a](fig.png) ![b](sub/g.png) ![c](/abs/h.png) ![d](https://x.org/i.png) [e](notes.md)"
    assert relocate(md, "report/") == (
        "![a](report/fig.png) ![b](report/sub/g.png) ![c](/abs/h.png) ![d](https://x.org/i.png) [e](notes.md)"
    )


def test_command_line_shows_the_overrides_once(tmp_path: Path) -> None:
    assert overrides_of(tmp_path) == []
    (tmp_path / ".hydra").mkdir()
    (tmp_path / ".hydra" / "overrides.yaml").write_text("- experiment=obstacle\n- dmp.n_kernels=5\n")
    assert overrides_of(tmp_path) == ["experiment=obstacle", "dmp.n_kernels=5"]
    assert command_line([]) == "python -m pipeline stage=all"
    given = overrides_of(tmp_path)
    assert command_line(given) == "python -m pipeline stage=all experiment=obstacle dmp.n_kernels=5"
    assert command_line(["stage=all", *given[:1]]) == "python -m pipeline stage=all experiment=obstacle"
    assert command_line(["stage=[fit_dmp,grow_idmp]"]) == "python -m pipeline 'stage=[fit_dmp,grow_idmp]'"
    assert command_line(["experiment=letters", "+stage=score"]) == (
        "python -m pipeline experiment=letters +stage=score"
    )
    assert git_commit(tmp_path) == "unknown"  # not a repository
    assert re.fullmatch(r"[0-9a-f]{40}(\+dirty)?|unknown", git_commit())


def _accuracy_records() -> tuple[Plan, list[Rollout], list[Score]]:
    """Three sources at two kernel counts, two placements; case names that say nothing about either."""
    tasks = [
        Task(
            case=f"{src}-{i}",
            source=src,
            base=[f"{src}/0"],
            target=f"{src}/0",
            base_name=f"{src}-{i}",
            base_source=src,
            n_kernels=n,
        )
        for src in ("Angle", "A", "Sshape")
        for i, n in enumerate((5, 10))
    ]
    plan = Plan(
        kind=Kind.self, tasks=tasks, placements=["time", "random"], dmp_plus_solvers=["local", "global"]
    )
    methods = [
        (Method.dmp, "local"),
        (Method.dmp_plus, "local"),
        (Method.dmp_plus, "global"),
        (Method.idmp, "local"),
        (Method.dmp_equal_params, "local"),
    ]
    # MSE per source, in the order of ``methods``: 'A' and 'Angle' keep IDMP < DMP+ < DMP, 'Sshape' does not
    mse = {
        "A": (4.0, 2.0, 3.0, 1.0, 5.0),
        "Angle": (4.0, 2.0, 3.0, 1.0, 0.5),
        "Sshape": (4.0, 2.0, 3.0, 5.0, 6.0),
    }
    records, rows = [], []
    for task in tasks:
        for placement in plan.placements:
            for (m, solver), v in zip(methods, mse[task.source]):
                errors = np.array([1.0, 0.1, 0.05]) if m is Method.idmp else None
                r = _rollout(task.case, m, placement, solver, show_placement=True, errors=errors)
                records.append(r)
                rows.append(_score(r.case, r.label, "mse_mm2", v))
    return plan, records, rows


def test_accuracy_section_per_kernel_count_and_placement(tmp_path: Path) -> None:
    plan, records, rows = _accuracy_records()
    text, figures = accuracy.section(plan, records, rows, tmp_path, default_kernels=20)
    assert "### Kernels placed evenly spaced" in text and "### Kernels placed random (seeded)" in text
    assert "| n kernels | what | dmp | dmp_plus | dmp_plus_global | idmp | dmp_equal_params |" in text
    assert (
        "| n kernels | what | dmp_random | dmp_plus_random | dmp_plus_global_random | idmp_random "
        "| dmp_equal_params_random |"
    ) in text
    assert "| 5 | 'A' | 4 | 2 | 3 | 1 | 5 |" in text and "| 10 | 'A' | 4 | 2 | 3 | 1 | 5 |" in text
    assert "| 5 | median of 2 | 4 | 2 | 3 | 3 | 3.25 |" in text  # medians over 'Angle' and 'Sshape'
    assert "| evenly spaced | 5 | 'A' | holds | holds | IDMP lower |" in text
    assert "| random (seeded) | 10 | 'A' | holds | holds | IDMP lower |" in text
    assert (
        "no: IDMP ≥ DMP+ (per shape: holds on 1/2) | no: IDMP ≥ DMP+ (per shape: holds on 1/2) "
        "| IDMP lower (per shape: IDMP lower on 1/2) |"
    ) in text
    assert "same 5 and the same 10 initial kernels" in text
    names = {f.name for f in figures}
    assert names == {"fig3_accuracy_even.png", "fig3_accuracy_random.png", "accuracy_mse_distribution.png"}
    assert set(_links(text)) == names
    for f in figures:
        _png_ok(f)


def _styles_records() -> tuple[Plan, list[Rollout], list[Blend], list[Score]]:
    tasks = [
        Task(case=s, source=s, base=["a/0"], target=f"{s}/0", base_name="a", base_source="a")
        for s in ("w", "z")
    ]
    plan = Plan(kind=Kind.styles, tasks=tasks)
    errors = np.array([2.0, 0.2, 0.1])
    grown = [_rollout(s, Method.idmp, y=_path(k), errors=errors) for k, s in ((2.0, "w"), (3.0, "z"))]
    blend_list = [
        Blend(a="w", b="z", alpha=a, y=(1 - a) * _path(2.0) + a * _path(3.0)) for a in (0.0, 0.5, 1.0)
    ]
    rows = [
        _score("w", "idmp", "mse_mm2", 0.02),
        _score("z", "idmp", "mse_mm2", 0.5),
        _score("w", "idmp", "mse_ratio_pct", 0.5),
        _score("w", "idmp", "mse_ratio_base_pct", 0.25),
        _score("z", "idmp", "mse_ratio_pct", 2.0),
        _score("z", "idmp", "mse_ratio_base_pct", 1.5),
        _score("w-z", "idmp", "max_interp_step_ratio", 1.0),
    ]
    return plan, grown, blend_list, rows


def test_styles_section_reads_the_checks_from_the_scores(tmp_path: Path) -> None:
    plan, grown, blend_list, rows = _styles_records()
    executed = [(_entry("w", "w", "incremental_nn"), _path(2.0) + 1e-4), (_entry("w", "w", "pd"), _path(0.0))]
    text, figures = styles.section(plan, _path(), grown, blend_list, rows, executed, tmp_path)
    assert "## Experiment 2: multi-style skills from 'a' (2 increments, common features)" in text
    # MSE('a', target) is mse_ratio_pct's denominator: 0.02 * 100 / 0.5 = 4
    assert "| w | 4 | 0.02 | 0.5 | 0.25 | yes |" in text
    assert "| z | 25 | 0.5 | 2 | 1.5 | **no** |" in text
    assert "| w-z | 1 | yes |" in text
    assert {f.name for f in figures} == {"fig6_styles.png", "interpolation.png", "fig5b_drawing.png"}
    assert set(_links(text)) == {f.name for f in figures}
    for f in figures:
        _png_ok(f)


class _Hop:
    """A stand-in skill: a hop from ``x0`` to ``g`` over the obstacle."""

    def rollout(
        self,
        t: np.ndarray,
        x0: np.ndarray | None = None,
        g: np.ndarray | None = None,
        tau: float | None = None,
    ) -> np.ndarray:
        s = (t - t[0]) / (t[-1] - t[0])
        x0 = np.zeros(3) if x0 is None else np.asarray(x0)
        g = np.array([0.12, 0.0, 0.0]) if g is None else np.asarray(g)
        return x0 + np.outer(s, g - x0) + np.outer(np.sin(np.pi * s), [0.0, 0.0, 0.08])


def test_obstacle_section_reads_the_plan_checks_from_the_scores(tmp_path: Path) -> None:
    tasks = [
        Task(
            case=c,
            source=c,
            base=["low/0"],
            target=f"{c}/0",
            base_name="low",
            base_source="low",
            n_blocks=h,
            base_n_blocks=1,
        )
        for c, h in (("tall", 2), ("taller", 3))
    ]
    plan = Plan(kind=Kind.transfer, tasks=tasks)
    hop = _Hop().rollout(T)
    aligned = {"low/0": AlignedDemo("low", 0, T, hop, np.zeros_like(hop), np.zeros_like(hop))}
    errors = np.array([1.0, 0.1, 0.05])
    grown = [_rollout(c, Method.idmp, y=hop, errors=errors) for c in ("tall", "taller")]
    rows = [
        _score("low", "dmp_base", "plan_min_clearance_m", 0.004),
        _score("low", "dmp_base", "plan_collisions", 0.0),
        _score("low", "dmp_base", "plan_goal_error_m", 0.0001),
        _score("tall", "idmp", "plan_min_clearance_m", -0.001),
        _score("tall", "idmp", "plan_collisions", 3.0),
        _score("tall", "idmp", "plan_goal_error_m", 0.0),
    ]  # 'taller' not checked: its cells stay empty
    checked = obstacle_skills(plan, aligned, grown)
    assert [(c.name, c.method, c.stage, c.n_blocks) for c in checked] == [
        ("low", "dmp_base", "fit_dmp", 1),
        ("tall", "idmp", "grow_idmp", 2),
        ("taller", "idmp", "grow_idmp", 3),
    ]
    models = {"tall": _Hop(), "taller": _Hop()}
    executed = [(_entry(f"tall_t{k}", "tall", "incremental_nn", 2, k), hop) for k in (8, 0)]
    text, figures = obstacle.section(plan, aligned, grown, rows, checked, _Hop(), models, executed, tmp_path)
    assert "## Experiment 3: obstacles of 1-3 blocks (2 grown skill(s))" in text
    assert "| low | dmp_base | 1 | 4 | 0 | 0.1 |" in text
    assert "| tall | idmp | 2 | -1 | 3 | 0 |" in text
    assert "| taller | idmp | 3 | – | – | – |" in text
    assert "black dotted: executed under `incremental_nn` in simulation" in text
    assert {f.name for f in figures} == {"fig8ab_growth.png", "fig8cd_targets.png"}
    for f in figures:
        _png_ok(f)


def _sim_records(collisions: float = 0.0) -> tuple[list[Score], list[RunEntry]]:
    entries = [
        _entry("s_t0", "s", "pd", 2, 0),
        _entry("s_t0", "s", "incremental_nn", 2, 0),
        _entry("low_t0", "low", "incremental_nn", 1, 0),
    ]
    rows = [_score("s", "idmp", "mse_mm2", 1.0)]
    for e, goal in zip(entries, (0.003, 0.001, 0.01)):  # the 1-block run misses: not part of the claim
        rows += [
            _score(e.case, e.controller, "goal_error_m", goal),
            _score(e.case, e.controller, "collisions", collisions if e.n_blocks == 2 else 1.0),
            _score(e.case, e.controller, "min_clearance_m", 0.005),
        ]
    return rows, entries


def test_simulation_section_and_the_obstacle_claim() -> None:
    rows, entries = _sim_records()
    text = simulation.section(Kind.transfer, rows, entries)
    assert "2 executed trajectories per controller" in text
    assert text.index("| pd | goal_error_m |") < text.index("| incremental_nn | goal_error_m |")
    assert "| incremental_nn | goal_error_m | 0.0055 | 0.01 | 2 |" in text
    assert "Claim (2- and 3-block skills, 1 runs under `incremental_nn`)" in text
    assert "the claim holds." in text
    rows, entries = _sim_records(collisions=1.0)
    assert "does **not** hold" in simulation.section(Kind.transfer, rows, entries)
    assert "Claim" not in simulation.section(Kind.styles, rows, entries)
    assert "No simulation rows" in simulation.section(Kind.transfer, rows, [])


def test_simulation_loads_the_executed_paths_of_the_paper_controller(tmp_path: Path) -> None:
    assert simulation.load_entries(None) == [] and simulation.load_entries(tmp_path) == []
    entries = [_entry("s_t0", "s", "pd", 2, 0), _entry("s_t0", "s", "incremental_nn", 2, 0)]
    flags = dict.fromkeys(runs.FLAGS, 0)
    for k, e in enumerate(entries):
        runs.save_run(tmp_path / e.file, {"t": T, "x_exec": _path(float(k))}, flags)
    runs.save_summary(tmp_path, ["pd", "incremental_nn"], entries)
    assert simulation.load_entries(tmp_path) == entries
    ((entry, x),) = simulation.load_executed(tmp_path, entries)
    assert entry.controller == "incremental_nn" and np.array_equal(x, _path(1.0))


def test_scores_table_leaves_the_runs_out_and_growth_merges_shared_errors() -> None:
    rows, entries = _sim_records()
    table = build.scores_table(rows, entries)
    assert table.splitlines()[0] == "| case | metric | idmp |" and "| s | mse_mm2 | 1 |" in table
    assert "pd" in build.scores_table(rows, [])  # without runs every row is a trajectory's
    shared = np.array([1.0, 0.5, 0.25])
    grown = [
        _rollout("w", Method.idmp, errors=shared),
        _rollout("z", Method.idmp, errors=shared),
        _rollout("A", Method.idmp, "random", errors=np.array([2.0, 1.0]), show_placement=True),
        _rollout("A", Method.dmp),
    ]
    errors = build.growth_errors(grown, show_placement=True)
    assert list(errors) == ["w, z", "A_random"]
    assert list(build.growth_errors(grown, show_placement=False)) == ["w, z", "A"]
    table = build.growth_table(errors)
    assert "| skill | m=0 | m=1 | m=2 | e(1)/e(0) |" in table and "| w, z | 1 | 0.5 | 0.25 | 0.5 |" in table


def test_build_writes_the_report_from_the_stage_artifacts(tmp_path: Path) -> None:
    plan, records, rows = _accuracy_records()
    run_dir = tmp_path / "run"
    dirs = {name: run_dir / name for name in ("align", "fit_dmp", "grow_idmp", "simulate", "score", "report")}
    for d in dirs.values():
        d.mkdir(parents=True)
    plan_contract.save(dirs["align"], {}, plan)
    rollouts.save(dirs["fit_dmp"], [r for r in records if r.method is not Method.idmp])
    rollouts.save(dirs["grow_idmp"], [r for r in records if r.method is Method.idmp])
    runs.save_summary(dirs["simulate"], [], [])  # the simulate stage executed nothing
    (dirs["score"] / scores.SCORES).write_text(scores.to_csv(rows))
    (run_dir / ".hydra").mkdir()
    (run_dir / ".hydra" / "overrides.yaml").write_text("- experiment=quick\n")
    cfg = OmegaConf.create({"exp": {"name": "quick"}, "dmp": {"n_kernels": 20}})
    inputs = {k: v for k, v in dirs.items() if k != "report"}

    context = StageContext("report", BY_NAME["report"].config(cfg), dirs["report"], inputs, progress=False)
    outputs = report_stage.run(context)
    assert outputs[-1] == dirs["report"] / REPORT and all(p.exists() for p in outputs)
    text = outputs[-1].read_text()
    assert "# Report: experiment `quick` (self)" in text
    assert "- command: `python -m pipeline stage=all experiment=quick`" in text and "git `" in text
    assert "checks.csv" not in text and not (dirs["report"] / "checks.csv").exists()
    assert "## Experiment 1" in text and "### Growth" in text and "No simulation rows" in text
    assert "## Scores" in text and "| case | metric |" in text and "| mse_mm2 |" in text
    assert "composed config" in text
    assert {p.name for p in outputs[:-1]} == {p.name for p in figures(dirs["report"])}
    assert all((dirs["report"] / link).exists() for link in _links(text))
    assert all(link.startswith("report/") for link in _links(relocate(text, "report/")))


def test_report_stage_records_and_shows_only_the_figures_made(tmp_path: Path) -> None:
    import rerun as rr
    import rerun.chunk as rrc

    growth.figure({"A": np.array([1.0, 0.5, 0.2])}, tmp_path / "growth.png")
    growth.figure({"B": np.array([1.0, 0.1])}, tmp_path / "fig6_styles.png")
    view = report_stage.views(tmp_path, BY_NAME["report"].config(OmegaConf.create({})))
    assert view.name == "report"
    assert [v.origin for v in view.contents] == ["/report/fig6_styles", "/report/growth"]
    rec = rr.RecordingStream("test", recording_id="report")
    rec.save(tmp_path / "r.rrd")
    report_stage.record(rec, tmp_path, BY_NAME["report"].config(OmegaConf.create({})))
    rec.flush()
    del rec
    chunks = [
        c
        for c in rrc.RrdReader(tmp_path / "r.rrd").stream().collect().stream()
        if str(c.entity_path).startswith(report_stage.ROOT)
    ]
    assert {str(c.entity_path) for c in chunks} == {"/report/growth", "/report/fig6_styles"}
    assert all(c.is_static for c in chunks)


def test_rollouts_load_without_their_history_when_asked(tmp_path: Path) -> None:
    grown = _rollout("A", rollouts.Method.idmp, errors=np.array([0.3, 0.2, 0.1]))
    plain = _rollout("A", rollouts.Method.dmp)
    rollouts.save(tmp_path, [grown, plain])
    full, light = rollouts.load(tmp_path), rollouts.load(tmp_path, with_history=False)
    assert np.array_equal(full[0].history, grown.history) and light[0].history is None
    for a, b in zip(full, light):
        assert np.array_equal(a.y, b.y) and np.array_equal(a.target, b.target)
    assert np.array_equal(light[0].errors, grown.errors)
    assert light[0].grown and light[0].increments == 2 and not light[1].grown
