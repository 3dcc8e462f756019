"""The report's section of a session growing a stored skill (``skill=NAME``, :mod:`pipeline.skills.session`).

The experiment's own section needs the base demonstrations, which a stored skill's session does not
have (its base is the stored version); this one says what was grown from what.  The growth curves, the
simulation (warm-started against from-scratch) and the scores follow in the report's common sections.
"""

from __future__ import annotations

from collections.abc import Sequence

from pipeline.contracts.plan import Plan
from pipeline.contracts.rollouts import Rollout
from pipeline.report.markdown import Section, fmt, md_table

HEADER = ["case", "increments (all sessions)", "e(first)", "e(last)", "parameters / dim"]


def section(plan: Plan, grown: Sequence[Rollout]) -> Section:
    """What this session grew: the stored version it started from, and each case's skill after it."""
    rows = [
        [r.case, str(r.increments), fmt(float(r.errors[0])), fmt(float(r.errors[-1])), str(r.n_params)]
        for r in grown
        if r.grown
    ]
    if plan.creates_skill:
        heading = f"## Skill session: `{plan.skill}` created"
        what = (
            f"`{plan.skill}` was not in the store: this session fitted its DMP on the demonstrations of "
            f"`{plan.tasks[0].case}`, saved as v1 once the run is scored (the growth below is this run's "
            "comparison, not stored)."
        )
    else:
        heading = f"## Skill session: `{plan.skill}` grown from v{plan.skill_version}"
        what = (
            f"The base is the stored skill `{plan.skill}@v{plan.skill_version}` (no DMP was fitted); it kept "
            "growing towards this session's demonstrations, each case continuing from the one before (a "
            "multi-style skill: each case a new style).  The next version is saved once the run is scored."
        )
    text = [heading, "", what + f"  `python -m pipeline.skills history {plan.skill}` shows its life.", ""]
    text.append(md_table(HEADER, rows))
    return Section("\n".join(text), [])
