"""Scores of one closed-loop run (pure functions over the arrays ``simulate`` saves; no pybullet).

Every metric carries its unit in its name; all are deterministic functions of the run's arrays, so
``scores.csv`` stays value-for-value reproducible.

``joint_rms_rad``        RMS over time of the joint error ``e = q_d - q``, worst joint (rad)
``joint_max_rad``        largest ``|e_i|`` over time and joints (rad)
``envelope_max_frac``    largest ``|e_i| / b_i`` (b_i the active envelope bound): < 1 means inside
``rmse_m``               Cartesian RMSE of the executed pen tip against the planned path as commanded
                         (m): the skill's plan with the scene's deliberate press depth applied where it
                         lies on the plane (:meth:`pipeline.sim.WritingPlane.command`; 0.5 mm when
                         writing, none in the obstacle task, so there it is the plan itself).  Against
                         the raw plan a controller that presses the pen as commanded would be charged
                         the 0.5 mm it was told to press -- that is ``plan_rmse_m``.
``plan_rmse_m``          Cartesian RMSE against the raw plan (m), press depth included
``first_second_rmse_m``  ``rmse_m`` over the first ``window`` seconds: the learning transient that
                         reusing the previous skill's weights should shorten
``envelope_violations``  number of episodes with some joint on or outside its envelope
``violation_s``          total time outside the envelope (s)
``contact_force_err_n``  RMS of the controller's contact-force estimate error ``|F^_e(k) - F_e(k)|``
                         over the samples in contact, ``F^_e(k) = gain F_e(k-1)`` (one-sample-delayed
                         sensor, :mod:`pipeline.sim.scenes`) (N); 0 without contact
``contact_force_n``      mean magnitude of the contact force while in contact (N); 0 without contact
``min_clearance_m``      smallest arm-obstacle distance (m); only for runs with an obstacle
``collisions``           checked samples with a collision (arm-obstacle, or arm-table except the tip)
``goal_error_m``         distance of the final executed pen tip from the goal (m)
``completed``            1 if the whole plan was executed (no divergence, no early stop), else 0
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from idmp.control.tracking_metrics import cartesian_rmse, envelope_violations, first_window_error

#: Metric names in the order they are reported.
METRICS = (
    "joint_rms_rad",
    "joint_max_rad",
    "envelope_max_frac",
    "rmse_m",
    "plan_rmse_m",
    "first_second_rmse_m",
    "envelope_violations",
    "violation_s",
    "contact_force_err_n",
    "contact_force_n",
    "min_clearance_m",
    "collisions",
    "goal_error_m",
    "completed",
)


def contact_force_error(force: np.ndarray, gain: float) -> tuple[float, float]:
    """(RMS estimate error, mean magnitude) of the contact force over the samples in contact (N)."""
    f = np.asarray(force, dtype=float).reshape(-1, 3)
    touching = np.linalg.norm(f, axis=1) > 0
    if not touching.any():
        return 0.0, 0.0
    estimate = np.vstack([np.zeros((1, 3)), gain * f[:-1]])  # the reading of the step before
    err = np.linalg.norm(estimate - f, axis=1)[touching]
    return float(np.sqrt(np.mean(err**2))), float(np.mean(np.linalg.norm(f[touching], axis=1)))


def run_metrics(run: Mapping[str, Any], *, window: float = 1.0) -> dict[str, float]:
    """All metrics of one run.

    ``run`` holds the arrays of a ``simulate/<case>__<controller>.npz``: ``t, x_plan, x_cmd, x_exec, e,
    lower, upper, contact_force, clearance, goal, force_gain, completed, collisions, has_obstacle``
    (the last three may come from ``flags``).  A run that stopped before its first sample scores
    ``completed = 0`` and infinite errors.
    """
    t = np.asarray(run["t"], dtype=float)
    e = np.asarray(run["e"], dtype=float).reshape(len(t), -1)
    out: dict[str, float] = {}
    if len(t) == 0:
        inf = float("inf")
        out.update(
            joint_rms_rad=inf,
            joint_max_rad=inf,
            envelope_max_frac=inf,
            rmse_m=inf,
            plan_rmse_m=inf,
            first_second_rmse_m=inf,
            envelope_violations=1.0,
            violation_s=0.0,
        )
    else:
        lower, upper = (np.asarray(run[k], dtype=float).reshape(e.shape) for k in ("lower", "upper"))
        bound = np.where(e > 0, upper, -lower)
        x, cmd, plan = (np.asarray(run[k], float) for k in ("x_exec", "x_cmd", "x_plan"))
        v = envelope_violations(t, e, lower, upper)
        out.update(
            joint_rms_rad=float(np.sqrt(np.mean(e**2, axis=0)).max()),
            joint_max_rad=float(np.abs(e).max()),
            envelope_max_frac=float(np.max(np.abs(e) / bound)),
            rmse_m=cartesian_rmse(x, cmd),
            plan_rmse_m=cartesian_rmse(x, plan),
            first_second_rmse_m=first_window_error(t, x, cmd, window),
            envelope_violations=float(v["count"]),
            violation_s=float(v["duration"]),
        )
    out["contact_force_err_n"], out["contact_force_n"] = contact_force_error(
        run["contact_force"], float(run["force_gain"])
    )
    clearance = np.asarray(run["clearance"], dtype=float).reshape(-1, 2)
    if bool(run["has_obstacle"]):
        out["min_clearance_m"] = float(clearance[:, 1].min()) if len(clearance) else float("inf")
    out["collisions"] = float(run["collisions"])
    x_exec = np.asarray(run["x_exec"], dtype=float)
    goal = np.asarray(run["goal"], dtype=float)
    out["goal_error_m"] = float(np.linalg.norm(x_exec[-1] - goal)) if len(x_exec) else float("inf")
    out["completed"] = float(bool(run["completed"]))
    return {k: out[k] for k in METRICS if k in out}


__all__ = ["METRICS", "contact_force_error", "run_metrics"]
