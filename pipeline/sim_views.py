"""The ``simulate`` stage's recording: per executed trajectory the plan, every controller's path, the
obstacle's boxes and one time-series entity per quantity and unit, and the stage's blueprint tab.

Moved out of :mod:`pipeline.stages.simulate` (which delegates its ``record`` and ``views`` here) so
that the stage module stays about running the simulations.  ``stage_root`` is the stage's entity root.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from omegaconf import DictConfig

from pipeline.contracts import runs
from pipeline.obstacle_geometry import OBSTACLE
from pipeline.recording import REFERENCE, colour, log_path, shade, top_down

__all__ = ["SERIES_UNITS", "joint_entity", "log_obstacle", "record", "views"]


#: The time-series views of a case: entity name under ``/sim/<case>`` -> view title (one unit each).
SERIES_UNITS = {
    "tracking_error_mm": "Cartesian tracking error |x_exec - x_cmd| (mm)",
    "torque_Nm": "joint torques (N m)",
    "contact_force_N": "contact force |F| (N)",
}


def joint_entity(j: int) -> str:
    return f"joint{j}_error_rad"


def _series(
    rec: rr.RecordingStream,
    entity: str,
    t: np.ndarray,
    values: np.ndarray,
    names: list[str],
    colours: list[tuple[int, int, int]],
) -> None:
    """One entity, one unit: ``values`` (T,) or (T, k) over ``time``, each column named and coloured."""
    v = np.asarray(values, dtype=float)
    v = v[:, None] if v.ndim == 1 else v
    rec.log(entity, rr.SeriesLines(colors=colours, names=names), static=True)
    rec.send_columns(
        entity,
        indexes=[rr.TimeColumn("time", duration=t)],
        columns=rr.Scalars.columns(scalars=v.reshape(-1)).partition([v.shape[1]] * len(v)),
    )


def log_obstacle(rec: rr.RecordingStream, entity: str, n_blocks: int) -> None:
    """The obstacle's cubes and lip as boxes (task frame, metres), static."""
    boxes = OBSTACLE.boxes(n_blocks)
    rec.log(
        entity,
        rr.Boxes3D(
            centers=[b.center for b in boxes],
            half_sizes=[b.half_extents for b in boxes],
            labels=[b.name for b in boxes],
            colors=[(160, 160, 160)] * len(boxes),
            fill_mode=rr.components.FillMode.Solid,
        ),
        static=True,
    )


def record(rec: rr.RecordingStream, stage_dir: Path, cfg: DictConfig, stage_root: str) -> None:
    """Per executed trajectory ``<stage_root>/<case>/``: ``plan`` and ``executed/<controller>`` (3-D strips),
    ``obstacle`` (boxes, obstacle scenes), and one entity per quantity and controller, each one unit:
    ``joint<i>_error_rad/<controller>`` (error, lower and upper envelope bound),
    ``tracking_error_mm/<controller>`` (|x_exec - x_cmd|), ``torque_Nm/<controller>`` (every joint),
    ``contact_force_N/<controller>`` (magnitude), on timeline ``time``, every ``1 / (dt record_hz)``-th
    sample (~100 Hz; the full-rate data stays in the run's arrays).  Colours by controller
    (:func:`pipeline.recording.colour`)."""
    every = max(1, int(round(1.0 / (float(cfg.sim.dt) * float(cfg.sim.record_hz)))))
    planned: set[str] = set()
    for entry in runs.load_summary(stage_dir)[1]:
        d = runs.load_run(stage_dir / entry.file)
        root = f"{stage_root}/{entry.case}"
        if entry.case not in planned:
            planned.add(entry.case)
            log_path(rec, f"{root}/plan", d["x_plan"][::every], REFERENCE)
            if entry.n_blocks:
                log_obstacle(rec, f"{root}/obstacle", int(entry.n_blocks))
        if len(d["t"]) == 0:
            continue
        c, rgb = entry.controller, colour(entry.controller)
        t = d["t"][::every] - d["t"][0]
        log_path(rec, f"{root}/executed/{c}", d["x_exec"][::every], rgb)
        for j in range(d["e"].shape[1]):
            values = np.column_stack([d[k][::every, j] for k in ("e", "lower", "upper")])
            names = [f"{c} error", f"{c} lower bound", f"{c} upper bound"]
            _series(
                rec,
                f"{root}/{joint_entity(j)}/{c}",
                t,
                values,
                names,
                [rgb, shade(rgb, 0.55), shade(rgb, 0.55)],
            )
        err_mm = np.linalg.norm(d["x_exec"][::every] - d["x_cmd"][::every], axis=1) * 1e3
        _series(rec, f"{root}/tracking_error_mm/{c}", t, err_mm, [c], [rgb])
        n = d["tau"].shape[1]
        _series(
            rec,
            f"{root}/torque_Nm/{c}",
            t,
            d["tau"][::every],
            [f"{c} joint{j}" for j in range(n)],
            [shade(rgb, 0.6 * j / max(n - 1, 1)) for j in range(n)],
        )
        force = np.linalg.norm(d["contact_force"][::every], axis=1)
        _series(rec, f"{root}/contact_force_N/{c}", t, force, [c], [rgb])


def views(stage_dir: Path, cfg: DictConfig, stage_root: str) -> rrb.Container | rrb.View:
    """One sub-tab per executed trajectory (one case at a time): the 3-D plan, executions and obstacle
    (seen from above on the writing plane), and one time-series view per quantity, named with its unit."""
    entries = runs.load_summary(stage_dir)[1]
    cases = list(dict.fromkeys(e.case for e in entries))
    with_samples = [e for e in entries if e.samples]
    n_joints = runs.load_run(stage_dir / with_samples[0].file)["e"].shape[1] if with_samples else 0
    obstacle = {e.case for e in entries if e.n_blocks}
    tabs = []
    for case in cases:
        root = f"{stage_root}/{case}"
        eye = None
        if case not in obstacle:  # plane runs: the writing plane seen from above
            plan = runs.load_run(stage_dir / next(e.file for e in entries if e.case == case))["x_plan"]
            eye = top_down(plan[:, :2]) if len(plan) else None
        series = [
            rrb.TimeSeriesView(origin=f"{root}/{joint_entity(j)}", name=f"joint {j} error vs envelope (rad)")
            for j in range(n_joints)
        ] + [rrb.TimeSeriesView(origin=f"{root}/{k}", name=title) for k, title in SERIES_UNITS.items()]
        tabs.append(
            rrb.Horizontal(
                rrb.Spatial3DView(origin=root, name=f"{case}: planned vs executed (m)", eye_controls=eye),
                rrb.Grid(*series),
                name=case,
            )
        )
    return rrb.Tabs(*tabs, name="sim") if tabs else rrb.Spatial3DView(origin=stage_root, name="sim")
