"""The whole report: ``report.md`` and its figures, from the artifacts of the stages before ``report``.

:func:`build` loads the records through :mod:`pipeline.contracts` (never a live computation of another
stage: the skills are read from their files) and writes, into the report stage's directory:

* the header: experiment, the stages' warnings, the command line, the code's git state, the cases
  and methods;
* the experiment's section (:mod:`~pipeline.report.accuracy`, :mod:`~pipeline.report.styles` or
  :mod:`~pipeline.report.obstacle`, by the plan's kind) with its figures; or, for a report about one's
  own skill (``exp.report=skill``: ``experiment=own`` and ``grow``), :mod:`~pipeline.report.own_skill`:
  the verdict and what to change, first, then the skill's fit, execution and figures;
* *Growth*: Algorithm 1's e per increment of every grown skill (``growth.png``);
* the simulation (:mod:`~pipeline.report.simulation`);
* *Scores*: the trajectory rows of ``scores.csv`` as one table;
* the configuration: every section the report stage declares (the method's), as composed.

The checks of the paper's claims are rows of ``scores.csv`` (the ``score`` stage computes them); the
report reads them there and compares them with :mod:`pipeline.contracts.claims`, so nothing it states
can disagree with the scores.  The app copies ``report.md`` to the run directory with its figure links
rewritten (:func:`pipeline.report.markdown.relocate`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from idmp import StopCriterion
from pipeline.config import ReportKind
from pipeline.contracts import blends, models, rollouts, scores
from pipeline.contracts import plan as plan_contract
from pipeline.contracts.obstacle import obstacle_skills
from pipeline.contracts.plan import Kind, Plan
from pipeline.contracts.report import REPORT
from pipeline.contracts.rollouts import Rollout, placement_suffix
from pipeline.contracts.runs import RunEntry
from pipeline.contracts.scores import Score
from pipeline.contracts.stage import StageConfig
from pipeline.figures import growth
from pipeline.report import accuracy, obstacle, own_skill, simulation, skill, styles
from pipeline.report.markdown import Section, md_table
from pipeline.report.provenance import command_line, git_commit, overrides_of
from pipeline.runtime import artifacts

#: Cases listed one by one in the header, the scores table and the growth table; beyond this the
#: header is cut short, the scores table shows the key metric only and the growth table the median.
MAX_DETAILED_CASES = 12
#: The scores table's metrics for a run of few cases (``mse_mm2`` alone for many).
DETAILED_METRICS = ("mse_mm2", "max_dev_mm", "n_params", "increments")


def header(
    cfg: StageConfig, plan: Plan, rows: Sequence[Score], run_dir: Path, warnings: Sequence[str] = ()
) -> str:
    """Which experiment (and the stages' ``warnings`` under its title), how to run it again, on which
    code, on which cases, with which methods."""
    cases = [t.case for t in plan.tasks]
    more = " ..." if len(cases) > MAX_DETAILED_CASES else ""
    title = "Skill report" if cfg.exp.report is ReportKind.skill else "Report"
    return "\n".join(
        [
            f"# {title}: experiment `{cfg.exp.name}` ({plan.kind.value})",
            "",
            *([*simulation.warning_lines(warnings), ""] if warnings else []),
            f"- command: `{command_line(overrides_of(run_dir))}`",
            f"- code: git `{git_commit()}`",
            f"- run directory: `{run_dir.name}`; {len(cases)} case(s): "
            f"{', '.join(cases[:MAX_DETAILED_CASES])}{more}",
            f"- methods: {', '.join(dict.fromkeys(s.method for s in rows))}",
        ]
    )


def growth_errors(grown: Sequence[Rollout], show_placement: bool) -> dict[str, np.ndarray]:
    """Algorithm 1's e of every grown skill, by skill name (``<case>[_<placement>]``).

    A multi-style skill has one e, summed over its styles: one curve named by all of them.
    """
    errors: dict[str, np.ndarray] = {}
    for r in grown:
        if not r.grown:
            continue
        e = np.asarray(r.errors)
        name = r.case + (placement_suffix(r.placement) if show_placement else "")
        same = next((k for k, v in errors.items() if v.shape == e.shape and np.array_equal(v, e)), None)
        if same is None:
            errors[name] = e
        else:
            errors[f"{same}, {name}"] = errors.pop(same)
    return errors


def growth_table(errors: Mapping[str, np.ndarray], criterion: StopCriterion = StopCriterion.sum) -> str:
    """Algorithm 1's e at m = 0, 1, 5 and M, and e(1)/e(0): how much of the change the first node makes.

    theta_C alone has n weights per dimension, so the first increment refits most of the new forcing.
    """
    ratio = lambda e: float(e[1] / e[0]) if len(e) > 1 and e[0] > 0 else float("nan")  # noqa: E731
    if len(errors) > MAX_DETAILED_CASES:
        stack = [np.asarray(e) for e in errors.values()]
        M = min(len(e) for e in stack) - 1
        ms = [m for m in (0, 1, 5, M) if m <= M]
        ratios = [ratio(e) for e in stack if not np.isnan(ratio(e))]
        rows = [
            [
                "median",
                *[float(np.median([e[m] for e in stack])) for m in ms],
                float(np.median(ratios)) if ratios else float("nan"),
            ]
        ]
        return f"Algorithm 1's {criterion.symbol} (m), median over {len(stack)} skills:\n\n" + md_table(
            ["", *[f"m={m}" for m in ms], "e(1)/e(0)"], rows
        )
    marks = lambda e: [m for m in (0, 1, 5, len(e) - 1) if m < len(e)]  # noqa: E731
    ms = marks(next(iter(errors.values())))
    rows = [[name, *[float(e[m]) for m in marks(e)][: len(ms)], ratio(e)] for name, e in errors.items()]
    head = ["skill", *[f"m={m}" for m in ms], "e(1)/e(0)"]
    return f"Algorithm 1's {criterion.symbol} (m):\n\n" + md_table(head, rows)


def growth_section(
    grown: Sequence[Rollout], show_placement: bool, out: Path, criterion: StopCriterion = StopCriterion.sum
) -> Section | None:
    """*Growth*: the table and ``growth.png`` of ``criterion``'s error; None when nothing was grown."""
    errors = growth_errors(grown, show_placement)
    if not errors:
        return None
    path = growth.figure(
        errors, out / "growth.png", title="Algorithm 1: e per increment", criterion=criterion
    )
    text = "### Growth\n\n" + growth_table(errors, criterion) + "\n\n![Growth](growth.png)"
    return Section(text, [path])


def scores_table(rows: Sequence[Score], entries: Sequence[RunEntry]) -> str:
    """The trajectory scores as one table: case x metric rows, a column per method (the simulated
    runs have their own section; a large run shows the key metric only)."""
    runs = simulation.run_keys(entries)
    traj = [s for s in rows if (s.case, s.method) not in runs]
    cases = list(dict.fromkeys(s.case for s in traj))
    methods = list(dict.fromkeys(s.method for s in traj))
    metrics = DETAILED_METRICS if len(cases) <= MAX_DETAILED_CASES else ("mse_mm2",)
    value = {(s.case, s.metric, s.method): s.value for s in traj}
    table = [
        [c, m, *[value.get((c, m, meth), float("nan")) for meth in methods]]
        for c in cases
        for m in metrics
        if any((c, m, x) in value for x in methods)
    ]
    return md_table(["case", "metric", *methods], table)


def config_section(cfg: StageConfig) -> str:
    """The sections of the configuration the stage declares (the method's, which reproduce the run's
    results), folded."""
    config_yaml = OmegaConf.to_yaml({name: OmegaConf.structured(getattr(cfg, name)) for name in cfg.declared})
    return (
        "## Configuration\n\n<details><summary>composed config</summary>\n\n```yaml\n"
        + config_yaml
        + "```\n\n</details>"
    )


def experiment_section(
    cfg: StageConfig,
    plan: Plan,
    inputs: Mapping[str, Path],
    fitted: Sequence[Rollout],
    grown: Sequence[Rollout],
    rows: Sequence[Score],
    entries: Sequence[RunEntry],
    out: Path,
) -> Section:
    """The section of the plan's kind, its records loaded from the stage directories; a report about
    one's own skill (``exp.report=skill``) on its demonstrations or a stored skill's session: the
    skill's section instead of the paper's claims."""
    if cfg.exp.report is ReportKind.skill and (plan.skill is not None or plan.kind is Kind.self):
        return own_skill.section(cfg, plan, inputs, fitted, grown, rows, entries, out)
    if plan.skill is not None:
        return skill.section(plan, grown)
    if plan.kind is Kind.self:
        return accuracy.section(plan, [*fitted, *grown], rows, out, cfg.dmp.n_kernels)
    aligned = plan_contract.load_aligned(inputs["align"])
    sim_dir = inputs.get("simulate")
    executed = simulation.load_executed(sim_dir, entries) if sim_dir is not None else []
    task0 = plan.tasks[0]
    if plan.kind is Kind.styles:
        base_demo = aligned[task0.base[0]].x
        return styles.section(plan, base_demo, grown, blends.load(inputs["grow_idmp"]), rows, executed, out)
    skills = obstacle_skills(plan, aligned, grown)
    grown_models = {s.name: s.load(inputs) for s in skills if s.stage == "grow_idmp"}
    base = models.load_model(inputs["fit_dmp"], task0.case)
    return obstacle.section(plan, aligned, grown, rows, skills, base, grown_models, executed, out)


def build(cfg: StageConfig, inputs: Mapping[str, Path], out: Path, run_dir: Path) -> list[Path]:
    """Write ``report.md`` and its figures into ``out``; return their paths (``report.md`` last).

    Parameters
    ----------
    cfg : StageConfig
        The report stage's sections (``exp.name``, ``dmp.n_kernels``; all shown at the end).
    inputs : mapping of str to Path
        The directories of ``align``, ``fit_dmp``, ``grow_idmp``, ``simulate`` and ``score``.
    out : Path
        The report stage's directory.
    run_dir : Path
        The run directory (its ``.hydra/overrides.yaml`` gives the command line).
    """
    plan = plan_contract.load_plan(inputs["align"])
    fitted = rollouts.load(inputs["fit_dmp"])
    grown = rollouts.load(inputs["grow_idmp"])
    rows = scores.read(inputs["score"] / scores.SCORES)
    entries = simulation.load_entries(inputs.get("simulate"))
    warnings = simulation.load_warnings(inputs.get("simulate"))

    sections = [experiment_section(cfg, plan, inputs, fitted, grown, rows, entries, out)]
    grew = growth_section(grown, plan.compares_placements, out, cfg.idmp.criterion)
    if grew is not None:
        sections.append(grew)
    body = [s.text for s in sections]
    body.append(simulation.section(plan.kind, rows, entries, warnings))
    body.append("## Scores\n\n" + scores_table(rows, entries))
    body.append(config_section(cfg))
    text = header(cfg, plan, rows, run_dir, warnings) + "\n\n" + "\n\n".join(body) + "\n"
    return [*(f for s in sections for f in s.figures), artifacts.save_text(out / REPORT, text)]
