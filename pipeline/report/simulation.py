"""The simulated runs in the report: their table, and experiment 3's claim under the paper's controller.

Which rows of ``scores.csv`` are simulations is read from the ``simulate`` stage's
:class:`~pipeline.contracts.runs.RunEntry` list (a run's case and controller are a row's case and
method), and the controllers are ordered as :class:`~pipeline.contracts.runs.Controller` lists them.
The ``simulate`` stage may have executed nothing (``sim.enabled=false``, or no case selected): the
section then says so instead of showing an empty table.  The stage's warnings (``sim.cases`` naming no
case of the experiment) open the section, and the report's header repeats them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pipeline.contracts import runs
from pipeline.contracts.claims import CLAIM_MIN_BLOCKS, MAX_GOAL_ERROR_M, MIN_CLEARANCE_M
from pipeline.contracts.plan import Kind
from pipeline.contracts.runs import PAPER_CONTROLLER, Controller, RunEntry
from pipeline.contracts.scores import Score
from pipeline.report.markdown import md_table

#: The run metrics the table shows (of those ``scores.csv`` holds), in this order.
SIM_METRICS = ("rmse_m", "goal_error_m", "min_clearance_m", "collisions", "envelope_violations", "completed")
#: Metrics whose worst case is the smallest value (for the others it is the largest).
WORST_IS_MIN = ("min_clearance_m", "completed")
#: Experiment 3's claim is about the skills grown over obstacles of at least this many blocks.

#: One executed run and the pen path the arm drove (``x_exec``, task frame, metres).
Executed = tuple[RunEntry, np.ndarray]


def load_entries(sim_dir: Path | None) -> list[RunEntry]:
    """The runs the ``simulate`` stage executed, in order ([] when it wrote no summary)."""
    if sim_dir is None or not (sim_dir / runs.SUMMARY).exists():
        return []
    return runs.load_summary(sim_dir)[1]


def load_warnings(sim_dir: Path | None) -> list[str]:
    """The ``simulate`` stage's warnings ([] without any, or without a summary)."""
    if sim_dir is None or not (sim_dir / runs.SUMMARY).exists():
        return []
    return runs.load_warnings(sim_dir)


def warning_lines(warnings: Sequence[str]) -> list[str]:
    """The stage's warnings as Markdown quote lines, one each."""
    return [f"> **WARNING** (simulate): {w}" for w in warnings]


def load_executed(
    sim_dir: Path, entries: Sequence[RunEntry], controller: str = PAPER_CONTROLLER.value
) -> list[Executed]:
    """The executed pen paths of one controller's runs (the figures draw them over the plans)."""
    chosen = [e for e in entries if e.controller == controller]
    return [(e, runs.load_run(sim_dir / e.file)["x_exec"]) for e in chosen]


def run_keys(entries: Sequence[RunEntry]) -> set[tuple[str, str]]:
    """(case, method) of the simulation rows of ``scores.csv``."""
    return {(e.case, e.controller) for e in entries}


def sim_rows(scores: Sequence[Score], entries: Sequence[RunEntry]) -> list[Score]:
    keys = run_keys(entries)
    return [s for s in scores if (s.case, s.method) in keys]


def section(
    kind: Kind, scores: Sequence[Score], entries: Sequence[RunEntry], warnings: Sequence[str] = ()
) -> str:
    """Median and worst case of each run metric per controller (and, for experiment 3, the claim),
    after the stage's ``warnings``."""
    rows_of_runs = sim_rows(scores, entries)
    parts = ["## Simulation (stage `simulate`)", ""]
    if warnings:
        parts += [*warning_lines(warnings), ""]
    if not rows_of_runs:
        return "\n".join(
            parts
            + [
                "No simulation rows in `scores.csv`: the `simulate` stage did not run or executed "
                "nothing for this experiment."
            ]
        )
    controllers = [c.value for c in Controller if any(s.method == c.value for s in rows_of_runs)]
    metrics = [m for m in SIM_METRICS if any(s.metric == m for s in rows_of_runs)]
    cases = list(dict.fromkeys(s.case for s in rows_of_runs))
    rows = []
    for c in controllers:
        for m in metrics:
            vals = [s.value for s in rows_of_runs if s.method == c and s.metric == m]
            if vals:
                worst = min(vals) if m in WORST_IS_MIN else max(vals)
                rows.append([c, m, float(np.median(vals)), worst, len(vals)])
    parts += [
        f"{len(cases)} executed trajectories per controller; the worst case is the maximum (minimum for "
        "clearance, completed).",
        "",
        md_table(["controller", "metric", "median", "worst", "runs"], rows),
    ]
    if kind is Kind.transfer:
        parts += ["", claim_obstacle(rows_of_runs, entries)]
    return "\n".join(parts)


def claim_obstacle(rows_of_runs: Sequence[Score], entries: Sequence[RunEntry]) -> str:
    """Experiment 3's claim under the paper's controller, in words: every target of the skills of
    :data:`CLAIM_MIN_BLOCKS` and more blocks reached, no collision, clearance >= :data:`MIN_CLEARANCE_M`.

    The run's obstacle height is the :class:`RunEntry`'s ``n_blocks``.
    """
    paper = PAPER_CONTROLLER.value
    blocks = {(e.case, e.controller): e.n_blocks for e in entries}
    tall = lambda s: (blocks.get((s.case, s.method)) or 0) >= CLAIM_MIN_BLOCKS  # noqa: E731
    mine = [s for s in rows_of_runs if s.method == paper and tall(s)]
    if not mine:
        return f"No `{paper}` runs of the 2- and 3-block skills: the claim cannot be checked here."
    by = lambda m: [s.value for s in mine if s.metric == m]  # noqa: E731
    goal, col, clr = by("goal_error_m"), by("collisions"), by("min_clearance_m")
    ok_goal = bool(goal) and max(goal) < MAX_GOAL_ERROR_M
    ok_col = bool(col) and max(col) == 0
    ok_clr = bool(clr) and min(clr) >= MIN_CLEARANCE_M
    n = len({s.case for s in mine})
    verdict = "holds" if ok_goal and ok_col and ok_clr else "does **not** hold"
    yes = lambda ok: "yes" if ok else "no"  # noqa: E731
    nan = float("nan")
    return (
        f"Claim (2- and 3-block skills, {n} runs under `{paper}`): max goal error "
        f"{(max(goal) * 1e3 if goal else nan):.3g} mm (< {MAX_GOAL_ERROR_M * 1e3:g}: {yes(ok_goal)}), "
        f"collisions {(sum(col) if col else nan):.0f} (0: {yes(ok_col)}), min clearance "
        f"{(min(clr) * 1e3 if clr else nan):.3g} mm (≥ {MIN_CLEARANCE_M * 1e3:g}: {yes(ok_clr)}) "
        f"— the claim {verdict}."
    )
