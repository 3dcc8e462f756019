"""The report about one's own skill (``exp.report=skill``: ``experiment=own`` and ``grow``).

The paper's experiments ask whether its claims hold; someone who recorded a skill asks whether it is
good, and what to change if not.  This section answers that, from the same artifacts:

* *Verdict*, first: one line per finding against the bounds, and under every poor figure
  ``**What to change:**`` lines naming the config keys (:mod:`pipeline.report.advice`);
* a stored skill's session: what was grown from what (:mod:`pipeline.report.skill`);
* *Fit*: per demonstration, the DMP's and the grown IDMP's RMS and max deviation, where along the path
  the fit is worst, and the model's size;
* *Execution*: per run, tracking, envelope, contact force, goal error, completion and speed, and per
  skill ``skill_<case>.png``: the demonstration, the skill and every controller's executed path in the
  demonstration's frame (:mod:`pipeline.figures.own_skill`);
* *Growth of the skill*: the increments used against the cap, the stop criterion and its tolerance.

Every number is read from the artifacts, into the records of :mod:`pipeline.report.skill_records`.
Tracking is judged on ``rmse_m``, the pen against the path it was commanded: ``plan_rmse_m`` (shown
beside it) also charges the controller the press depth the writing plane asks for on purpose
(:mod:`pipeline.sim.scoring`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path

from pipeline.contracts.plan import Plan
from pipeline.contracts.rollouts import Rollout
from pipeline.contracts.runs import RunEntry
from pipeline.contracts.scores import Score
from pipeline.contracts.stage import StageConfig
from pipeline.figures import own_skill as own_skill_figure
from pipeline.report import skill as skill_session
from pipeline.report.advice import BOUNDS, verdict
from pipeline.report.markdown import MISSING, Section, md_table
from pipeline.report.skill_records import MM, Execution, SkillCase, executions, mm, skill_cases

#: Figures drawn, one per skill; beyond this the tables speak alone.
MAX_FIGURES = 12


def fit_table(cases: Sequence[SkillCase]) -> str:
    rows = []
    for sc in cases:
        demo = f"`{sc.demo}`, {sc.duration_s:.3g} s, {len(sc.skill.t)} samples"
        for f in (sc.dmp, sc.idmp):
            if f is not None:
                where = f"{f.worst_s:.3g} s ({f.worst_frac:.0%} of the path)"
                inc = MISSING if f.increments is None else str(f.increments)
                rows.append([sc.case, demo, f.model, f.rms_mm, f.max_mm, where, f.n_kernels, inc, f.n_params])
    head = ["case", "demonstration", "model", "RMS (mm)", "max (mm)", "worst at", "kernels", "increments"]
    return md_table([*head, "weights / dim"], rows)


def growth_table(cases: Sequence[SkillCase]) -> str:
    rows = []
    for sc in cases:
        g = sc.growth
        reached = MISSING if g.reached is None else ("yes" if g.reached else "**no**")
        tol = "null" if g.tol is None else g.value(g.tol)
        rows.append([sc.case, f"{g.session} / {g.cap}", g.total, g.criterion.symbol, tol, g.value(g.final)])
        rows[-1].append(reached)
    head = ["case", "increments (session / cap)", "all sessions", "stop criterion", "tolerance", "final"]
    return md_table([*head, "reached"], rows)


def execution_table(runs_: Sequence[Execution]) -> str:
    rows = []
    for ex in runs_:
        violations = (
            f"**{ex.get('envelope_violations'):.0f} violation(s), {ex.get('violation_s'):.3g} s outside**"
        )
        outside = BOUNDS.left_envelope(ex)
        envelope = violations if outside else "inside"
        if ex.envelope is not None:
            envelope += f" (inside it: {ex.envelope})" if outside else f" ({ex.envelope})"
        scale = ex.entry.time_scale
        speed = "as planned" if scale == 1.0 else f"{scale:.3g}× slower"
        track = [ex.tracking_mm, ex.get("plan_rmse_m") * MM, envelope]
        force = [ex.get("envelope_max_frac"), ex.get("contact_force_n"), ex.get("contact_force_err_n")]
        done = "yes" if ex.completed else "**no**"
        rows.append([ex.entry.case, ex.name, *track, *force, ex.get("goal_error_m") * MM, done, speed])
    head = [
        "case",
        "controller",
        "tracking RMSE (mm)",
        "against the raw plan (mm)",
        "envelope",
        "peak / bound",
    ]
    tail = ["contact force (N)", "force estimate error (N)", "goal error (mm)", "completed", "speed"]
    return md_table([*head, *tail], rows)


def figure_name(case: str) -> str:
    """``skill_<case>.png``, with what a file name or a Markdown link would trip on replaced."""
    return f"skill_{re.sub(r'[^A-Za-z0-9_.-]', '_', case)}.png"


def figures(
    cases: Sequence[SkillCase], runs_: Sequence[Execution], out: Path
) -> tuple[list[str], list[Path]]:
    """Per skill, :func:`pipeline.figures.own_skill.figure` and its Markdown, saying which plan each run
    executed."""
    text, paths = [], []
    for sc in cases[:MAX_FIGURES]:
        mine = [ex for ex in runs_ if sc.case in (ex.entry.case, ex.entry.skill)]
        several = len({ex.entry.case for ex in mine}) > 1
        placed, notes = {}, []
        for ex in mine:
            name = f"{ex.name} ({ex.entry.case})" if several else ex.name
            if ex.path is None:
                notes.append(f"`{name}`: not drawn (no samples, or its plan is none of this run's rollouts)")
                continue
            placed[name] = (ex.path.t, ex.path.x)
            notes.append(f"`{name}` executed the `{ex.path.plan}` plan (to {mm(ex.path.mismatch_mm)})")
        r = sc.skill
        title = f"{sc.case}: demonstration, skill and executed paths (the demonstration's frame)"
        file = own_skill_figure.figure(
            r.t, r.target, r.y, placed, out / figure_name(sc.case), bound_mm=BOUNDS.fit_max_mm, title=title
        )
        paths.append(file)
        text += [f"![{sc.case}]({file.name})", ""]
        if notes:
            shift = "Executed paths moved into the demonstration's frame, x_exec + (y[0] − x_plan[0]): "
            text += [shift + "; ".join(notes) + ".", ""]
    return text, paths


def section(
    cfg: StageConfig,
    plan: Plan,
    inputs: Mapping[str, Path],
    fitted: Sequence[Rollout],
    grown: Sequence[Rollout],
    rows: Sequence[Score],
    entries: Sequence[RunEntry],
    out: Path,
) -> Section:
    """The section about the skill: verdict, (the stored skill's session), fit, execution and figures,
    growth.

    Parameters
    ----------
    cfg : StageConfig
        The report stage's sections: the advice names their keys and current values.
    inputs : mapping of str to Path
        The directories of ``fit_dmp`` and ``grow_idmp`` (the model files) and ``simulate`` (the runs).
    fitted, grown : sequence of Rollout
        The rollouts of ``fit_dmp`` and ``grow_idmp``.
    rows : sequence of Score
        ``scores.csv``.
    entries : sequence of RunEntry
        The ``simulate`` stage's runs.
    out : Path
        The report stage's directory (the figures are written there).
    """
    cases = skill_cases(cfg, plan, inputs, fitted, grown, rows)
    # the grown skills first: a plan as close to the DMP (a skill grown by 0 increments) is the skill's
    runs_ = executions(rows, entries, inputs.get("simulate"), [*grown, *fitted])
    parts = [verdict(cases, runs_, cfg, plan), ""]
    if plan.skill is not None:
        parts += [skill_session.section(plan, grown).text, ""]
    parts += [
        "## Fit",
        "",
        "Each demonstration against the DMP fitted to it and the skill grown from it (IDMP), in mm; bounds: "
        f"RMS {BOUNDS.fit_rms_mm:g}, max {BOUNDS.fit_max_mm:g}.  *Worst at*: where the distance to the "
        "demonstration is largest, from its start and as a share of its path length.",
        "",
        fit_table(cases),
        "",
        "## Execution",
        "",
        "Each run's pen against the path it was commanded (tracking RMSE, `rmse_m`; against the raw plan, "
        "`plan_rmse_m`, also counts the press depth the writing plane asks for), the joint errors against "
        "the envelope (peak / bound < 1: inside; one fitted with `controller.pen_bound` keeps the pen within "
        "that distance of the plan), the contact force and the controller's estimate error, the goal error; "
        f"bound on tracking: {BOUNDS.tracking_rmse_mm:g} mm.",
        "",
        execution_table(runs_) if runs_ else "Nothing was executed.",
        "",
    ]
    text, paths = figures(cases, runs_, out)
    parts += [*text, "## Growth of the skill", "", growth_table(cases)]
    return Section("\n".join(parts), paths)
