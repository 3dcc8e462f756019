"""Experiment 2 (``kind=styles``): one multi-style skill grown from the base letter towards every style.

Tables of the checks the ``score`` stage computed (``mse_ratio_pct`` and ``mse_ratio_base_pct`` per
style, ``max_interp_step_ratio`` per style pair) against the thresholds of
:mod:`pipeline.contracts.claims`; Figure 6 (the transition states), the blends (30) and Figure 5b (the
letters as the simulated arm drew them under the paper's controller, when ``simulate`` ran them).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pipeline.contracts import blends
from pipeline.contracts.blends import Blend
from pipeline.contracts.claims import MAX_INTERP_STEP_RATIO, MAX_MSE_RATIO_PCT
from pipeline.contracts.plan import Plan
from pipeline.contracts.rollouts import Method, Rollout
from pipeline.contracts.runs import PAPER_CONTROLLER
from pipeline.contracts.scores import Score, pivot
from pipeline.figures import drawing, interpolation, styles
from pipeline.report.markdown import Section, md_table, yes_no
from pipeline.report.simulation import Executed


def _get(table: dict[str, dict[str, float]], case: str, method: str) -> float:
    return table.get(case, {}).get(method, float("nan"))


def _within(value: float, limit: float) -> bool | None:
    return None if np.isnan(value) else bool(value <= limit)


def section(
    plan: Plan,
    base_demo: np.ndarray,
    grown: Sequence[Rollout],
    blend_list: Sequence[Blend],
    scores: Sequence[Score],
    executed: Sequence[Executed],
    out: Path,
) -> Section:
    """The experiment-2 section and its figures (written into ``out``).

    Parameters
    ----------
    plan : Plan
        Its first task names the base (``base_name``).
    base_demo : ndarray, shape (T, d)
        The base demonstration (drawn when no transition state is stored).
    grown : sequence of Rollout
        ``grow_idmp``'s rollouts: one grown IDMP rollout per style, with its transition states.
    blend_list : sequence of Blend
        The blends (30) of consecutive styles.
    scores : sequence of Score
        ``scores.csv``, with the checks' rows.
    executed : sequence of (RunEntry, ndarray)
        The pen paths of the paper's controller's runs (empty: not simulated).

    Notes
    -----
    ``MSE(base, target)`` is not a score of its own: it is the denominator of ``mse_ratio_pct``, so the
    table shows ``mse_mm2(IDMP) * 100 / mse_ratio_pct``.
    """
    base_name = plan.tasks[0].base_name
    styles_grown = [r for r in grown if r.method is Method.idmp]
    mse = pivot(scores, "mse_mm2")
    ratio = pivot(scores, "mse_ratio_pct")
    ratio_base = pivot(scores, "mse_ratio_base_pct")
    step_rows = pivot(scores, "max_interp_step_ratio")
    steps = {case: v[Method.idmp.value] for case, v in step_rows.items() if Method.idmp.value in v}
    M = max((int(r.increments or 0) for r in styles_grown), default=0)

    table = []
    for r in styles_grown:
        mse_g, pct = _get(mse, r.case, r.label), _get(ratio, r.case, r.label)
        mse_a = mse_g * 100.0 / pct if pct else float("nan")
        table.append(
            [
                r.case,
                mse_a,
                mse_g,
                pct,
                _get(ratio_base, r.case, r.label),
                yes_no(_within(pct, MAX_MSE_RATIO_PCT)),
            ]
        )
    step_table = [[k, v, yes_no(_within(v, MAX_INTERP_STEP_RATIO))] for k, v in steps.items()]
    parts = [f"## Experiment 2: multi-style skills from '{base_name}' ({M} increments, common features)", ""]
    parts += [
        f"`mse_ratio_pct` = 100 · MSE(grown style, target) / MSE('{base_name}', target) (mean squared "
        f"Euclidean error, sample by sample); `mse_ratio_base_pct` uses the m = 0 state (the DMP of "
        f"'{base_name}' generalised to the target) instead.  Goal: ≤ {MAX_MSE_RATIO_PCT:g} %.",
        "",
        md_table(
            [
                "style",
                f"MSE('{base_name}', target) mm²",
                "MSE(IDMP, target) mm²",
                "mse_ratio_pct",
                "mse_ratio_base_pct",
                f"≤ {MAX_MSE_RATIO_PCT:g} %",
            ],
            table,
        ),
        "",
        "`max_interp_step_ratio`: blends by (30) at alpha = 0, 0.1, ..., 1; the largest point-wise jump "
        "between neighbouring alphas over (the jump between the end styles) / (number of steps).  "
        f"Goal: ≤ {MAX_INTERP_STEP_RATIO:g}.",
        "",
        md_table(["styles", "max_interp_step_ratio", f"≤ {MAX_INTERP_STEP_RATIO:g}"], step_table),
    ]
    figures = []
    base_path = next((r.history[0] for r in styles_grown if r.history is not None), base_demo)
    targets = {r.case: r.target for r in styles_grown}
    histories = {r.case: r.history for r in styles_grown if r.history is not None}
    shown = {r.case: ratio[r.case][r.label] for r in styles_grown if r.label in ratio.get(r.case, {})}
    percent = {case: f"{v:.3g} %" for case, v in shown.items()}
    figures.append(
        styles.figure(
            base_path,
            targets,
            histories,
            out / "fig6_styles.png",
            every=5,
            labels=percent,
            base_name=base_name,
        )
    )
    parts += ["", "![Figure 6](fig6_styles.png)"]
    pairs = {k: [(float(b.alpha), b.y) for b in bs] for k, bs in blends.by_pair(blend_list).items()}
    if pairs:
        labels = {
            k: f"max step ratio {steps[blends.pair_case(*k)]:.3g}"
            for k in pairs
            if blends.pair_case(*k) in steps
        }
        figures.append(interpolation.figure(pairs, out / "interpolation.png", labels=labels))
        parts += ["", "![Interpolation](interpolation.png)"]
    # Figure 5b: the letters as the simulated arm drew them (the paper's controller, when it ran).
    paper = PAPER_CONTROLLER.value
    drawn = {e.case: x for e, x in executed if e.controller == paper}
    note = (
        f"plan (grey) and the pen path under {paper} (red) on the writing plane, mm"
        if drawn
        else "plans only: the simulate stage has no runs for these styles"
    )
    plans = {r.case: r.y for r in styles_grown}
    figures.append(drawing.figure(plans, drawn, out / "fig5b_drawing.png", note=note))
    parts += ["", "![Figure 5b](fig5b_drawing.png)"]
    return Section("\n".join(parts), figures)
