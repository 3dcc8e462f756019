"""The paper's claims the experiments check, as score metrics and thresholds (units in the names).

The ``score`` stage computes the check metrics into ``scores.csv``; the report reads them there and
compares them with these thresholds.

Experiment 2 (``kind=styles``):

``mse_ratio_pct``        100 * MSE(grown style, target) / MSE(demonstration 'a', target); goal <= 1 %.
``mse_ratio_base_pct``   the same against the m = 0 state (the DMP of 'a' generalised to the target).
``max_interp_step_ratio``  for a blend a -> b by (30) on N + 1 equally spaced alphas: the largest
                         point-wise jump between neighbouring alphas over (jump between the ends) / N;
                         1 means equal steps; goal <= 3 (no discontinuity).

Experiment 3 (``kind=transfer``), for every skill generalised to the nine targets by g:

``plan_min_clearance_m``  smallest signed distance of the planned path to the obstacle's boxes
                          (negative: the path enters a box);
``plan_collisions``       1 if the plan enters a box, else 0 (the skill's row: how many of the nine);
``plan_goal_error_m``     distance of the plan's last point to its target.

Under the paper's controller the executed skills of :data:`CLAIM_MIN_BLOCKS` and more blocks reach
every target (``goal_error_m`` < :data:`MAX_GOAL_ERROR_M`) without collision and with clearance >=
:data:`MIN_CLEARANCE_M`.
"""

from __future__ import annotations

MAX_MSE_RATIO_PCT = 1.0
MAX_INTERP_STEP_RATIO = 3.0
MAX_GOAL_ERROR_M = 0.002
MIN_CLEARANCE_M = 0.002
CLAIM_MIN_BLOCKS = 2

STYLE_METRICS = ("mse_ratio_pct", "mse_ratio_base_pct", "max_interp_step_ratio")
PLAN_METRICS = ("plan_min_clearance_m", "plan_collisions", "plan_goal_error_m")
CHECK_METRICS = STYLE_METRICS + PLAN_METRICS
