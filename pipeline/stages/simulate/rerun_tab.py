"""The ``simulate`` stage's recording: per executed trajectory the plan, every controller's path, the
obstacle's boxes and one time-series entity per quantity and unit, and the stage's blueprint tab.

Moved out of :mod:`pipeline.stages.simulate` (which delegates its ``record`` and ``views`` here) so
that the stage module stays about running the simulations.  ``stage_root`` is the stage's entity root.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from pipeline.contracts import runs
from pipeline.geometry.obstacle import OBSTACLE
from pipeline.viz.recording import (
    REFERENCE,
    colour,
    framing,
    log_path,
    log_series,
    log_task_frame,
    log_writing_plane,
    shade,
    top_down,
)

if TYPE_CHECKING:  # annotations only: the schema is not the stage's code (its cache key)
    from pipeline.config import SimConfig

__all__ = [
    "ENVELOPE_RGB",
    "SERIES_UNITS",
    "case_entity",
    "joint_entity",
    "network_entity",
    "log_obstacle",
    "record",
    "record_every",
    "views",
]


#: The time-series views of a case: entity name under ``/sim/<case>`` -> view title (one unit each).
SERIES_UNITS = {
    "tracking_error_mm": "Cartesian tracking error |x_exec - x_cmd| (mm)",
    "torque_Nm": "joint torques (N m)",
    "contact_force_N": "contact force |F| (N)",
}


#: The colour of the envelope's bounds beside the controllers' errors.
ENVELOPE_RGB = (120, 120, 120)


def record_every(sim: SimConfig) -> int:
    """The recording draws every this-many-th step of a run: ``1 / (dt record_hz)``."""
    return max(1, int(round(1.0 / (sim.dt * sim.record_hz))))


def case_entity(stage_root: str, case: str) -> str:
    """``<stage root>/<case>``: the entity under which everything of one executed trajectory is drawn
    (its plan, each controller's path, and the time series named by :func:`joint_entity` and
    :data:`SERIES_UNITS`)."""
    return f"{stage_root}/{case}"


def network_entity(stage_root: str) -> str:
    """``<stage_root>/network``: the networks' sizes after each executed trajectory, one series per
    controller that has a network."""
    return f"{stage_root}/network"


def joint_entity(j: int) -> str:
    """The entity, under a case's, of joint ``j``'s tracking error against its envelope (rad)."""
    return f"joint{j}_error_rad"


def log_obstacle(rec: rr.RecordingStream, entity: str, n_blocks: int) -> None:
    """The obstacle's cubes and lip as boxes (task frame, metres), static."""
    boxes = OBSTACLE.boxes(n_blocks)
    rec.log(
        entity,
        rr.Boxes3D(
            centers=[b.center for b in boxes],
            half_sizes=[b.half_extents for b in boxes],
            labels=[b.name for b in boxes],
            show_labels=False,  # on hover: grey on grey, they hid the path
            colors=[(160, 160, 160)] * len(boxes),
            fill_mode=rr.components.FillMode.Solid,
        ),
        static=True,
    )


def _same_bounds(a: dict, b: dict) -> bool:
    """Whether run ``a``'s envelope is run ``b``'s over ``a``'s length (a stopped run is shorter)."""
    n = len(a["t"])
    return n <= len(b["t"]) and all(np.array_equal(a[k], b[k][:n]) for k in ("lower", "upper"))


def _series(
    rec: rr.RecordingStream,
    entity: str,
    t: np.ndarray,
    columns: list[tuple[str, tuple[int, int, int], np.ndarray]],
) -> None:
    """One entity of one unit over ``time``: ``(name, colour, values)`` columns, each NaN-padded to
    ``t``'s length (a run stopped early: the viewer breaks its line there)."""
    values = np.full((len(t), len(columns)), np.nan)
    for i, (_, _, v) in enumerate(columns):
        values[: len(v), i] = v
    rec.log(
        entity,
        rr.SeriesLines(colors=[c for _, c, _ in columns], names=[n for n, _, _ in columns]),
        static=True,
    )
    rec.send_columns(
        entity,
        indexes=[rr.TimeColumn("time", duration=t)],
        columns=rr.Scalars.columns(scalars=values.reshape(-1)).partition([len(columns)] * len(t)),
    )


def _networks(entries: list[runs.RunEntry]) -> dict[str, list[int]]:
    """Each controller with a network: its size (centres) after each of its runs, in execution order."""
    sizes: dict[str, list[int]] = {}
    for e in entries:
        sizes.setdefault(e.controller, []).append(int(e.centres))
    return {c: n for c, n in sizes.items() if any(n)}


def _log_networks(rec: rr.RecordingStream, entries: list[runs.RunEntry], stage_root: str) -> None:
    """``<stage_root>/network/<controller>``: the network's centres after each executed trajectory, on
    timeline ``skill`` (the run's place in the execution order; also on ``time``, run k at k s).  The
    centres are added before each plan, where it leaves the covered region, so a run's size is constant
    while it runs: the size grows from skill to skill, and that is what is drawn."""
    for c, sizes in _networks(entries).items():
        entity = f"{network_entity(stage_root)}/{c}"
        style = {"colors": [colour(c)], "names": [f"{c} centres"]}
        # points as well as lines: a run of one trajectory is a single value
        rec.log(entity, rr.SeriesLines(**style), rr.SeriesPoints(**style, marker_sizes=[4.0]), static=True)
        log_series(rec, entity, "skill", np.arange(len(sizes)), np.asarray(sizes, float), also_time=True)


def record(rec: rr.RecordingStream, stage_dir: Path, sim: SimConfig, stage_root: str) -> None:
    """``<stage_root>/network/<controller>``: the network's size after each run (:func:`_log_networks`);
    per executed trajectory ``<stage_root>/<case>/``: ``plan`` and ``executed/<controller>`` (3-D strips),
    ``obstacle`` (boxes) or ``writing_plane`` (a flat box under the plan), ``task_frame`` (its axes), and
    one entity per quantity, each one unit, with one named series per controller (coloured by
    :func:`pipeline.viz.recording.colour`): ``joint<i>_error_rad`` (each controller's error, and the
    envelope's lower and upper bound: they depend on the plan's time only, so they are drawn once, or
    per controller where one's differs), ``tracking_error_mm`` (|x_exec - x_cmd|), ``torque_Nm`` (every
    joint), ``contact_force_N`` (magnitude), on timeline ``time``, every ``1 / (dt record_hz)``-th
    sample (the full-rate data stays in the run's arrays; a run stopped early ends in NaN).  One entity
    per quantity rather than per controller: each entity and each row costs the file ~1.4 kB and
    ~40 bytes, which for accuracy's 310 runs is the difference between ~8 and ~23 MB."""
    every = record_every(sim)
    entries = runs.load_summary(stage_dir)[1]
    _log_networks(rec, entries, stage_root)
    for case in dict.fromkeys(e.case for e in entries):
        root = case_entity(stage_root, case)
        of_case = [e for e in entries if e.case == case]
        loaded = [(e, runs.load_view(stage_dir / e.file, every)) for e in of_case]
        plan = loaded[0][1]["x_plan"]
        log_path(rec, f"{root}/plan", plan, REFERENCE)
        log_task_frame(rec, f"{root}/task_frame", plan)
        if of_case[0].n_blocks:
            log_obstacle(rec, f"{root}/obstacle", int(of_case[0].n_blocks))
        else:
            log_writing_plane(rec, f"{root}/writing_plane", plan)
        ran = [(e.controller, d) for e, d in loaded if len(d["t"])]
        if not ran:
            continue
        longest = max((d for _, d in ran), key=lambda d: len(d["t"]))
        t = longest["t"] - longest["t"][0]
        for c, d in ran:
            log_path(rec, f"{root}/executed/{c}", d["x_exec"], colour(c))
        envelopes = [("envelope", longest)] + [
            (f"{c} envelope", d) for c, d in ran if not _same_bounds(d, longest)
        ]
        for j in range(longest["e"].shape[1]):
            errors = [(f"{c} error", colour(c), d["e"][:, j]) for c, d in ran]
            bounds = [
                (f"{label} {side} bound", ENVELOPE_RGB, d[side][:, j])
                for label, d in envelopes
                for side in ("lower", "upper")
            ]
            _series(rec, f"{root}/{joint_entity(j)}", t, errors + bounds)
        tracking = [(c, colour(c), np.linalg.norm(d["x_exec"] - d["x_cmd"], axis=1) * 1e3) for c, d in ran]
        _series(rec, f"{root}/tracking_error_mm", t, tracking)
        torques = [
            (f"{c} joint{j}", shade(colour(c), 0.6 * j / max(d["tau"].shape[1] - 1, 1)), d["tau"][:, j])
            for c, d in ran
            for j in range(d["tau"].shape[1])
        ]
        _series(rec, f"{root}/torque_Nm", t, torques)
        forces = [(c, colour(c), np.linalg.norm(d["contact_force"], axis=1)) for c, d in ran]
        _series(rec, f"{root}/contact_force_N", t, forces)


def _seconds(start: float, end: float) -> rrb.TimeRange:
    """The range ``[start, end]`` seconds of timeline ``time``."""
    return rrb.TimeRange(
        start=rrb.TimeRangeBoundary.absolute(seconds=start), end=rrb.TimeRangeBoundary.absolute(seconds=end)
    )


def views(stage_dir: Path, sim: SimConfig, stage_root: str) -> rrb.Container | rrb.View:
    """One sub-tab per executed trajectory (one case at a time): the 3-D plan, executions and obstacle
    (seen from above on the writing plane) beside one time-series view per quantity, named with its unit
    and spanning the run: the joints' errors in one set of tabs, tracking error, torques and contact
    force in another, so that two plots are seen at a time at a size their legends leave readable."""
    entries = runs.load_summary(stage_dir)[1]
    cases = list(dict.fromkeys(e.case for e in entries))
    with_samples = [e for e in entries if e.samples]
    every = record_every(sim)
    n_joints = runs.load_view(stage_dir / with_samples[0].file, every)["e"].shape[1] if with_samples else 0
    obstacle = {e.case for e in entries if e.n_blocks}
    tabs = []
    for case in cases:
        root = case_entity(stage_root, case)
        first = runs.load_view(stage_dir / next(e.file for e in entries if e.case == case), every)
        plan = first["x_plan"]
        eye = None
        if len(plan):  # plane runs: the writing plane seen from above; obstacle runs obliquely
            eye = framing(plan) if case in obstacle else top_down(plan[:, :2])
        # the x axis spans the run, not the whole `time` timeline (which other tabs' increments extend)
        span = float(first["t"][-1] - first["t"][0]) if len(first["t"]) else None
        axis = rrb.TimeAxis(view_range=_seconds(0.0, span)) if span else None
        joints = [
            rrb.TimeSeriesView(
                origin=f"{root}/{joint_entity(j)}", name=f"joint {j} error vs envelope (rad)", axis_x=axis
            )
            for j in range(n_joints)
        ]
        others = [
            rrb.TimeSeriesView(origin=f"{root}/{k}", name=title, axis_x=axis)
            for k, title in SERIES_UNITS.items()
        ]
        tabs.append(
            rrb.Horizontal(
                rrb.Spatial3DView(origin=root, name=f"{case}: planned vs executed (m)", eye_controls=eye),
                rrb.Vertical(rrb.Tabs(*joints), rrb.Tabs(*others)),
                name=case,
            )
        )
    if _networks(entries):
        title = "network size (centres) after each executed trajectory (on time: run k at k s)"
        tabs.append(rrb.TimeSeriesView(origin=network_entity(stage_root), name=title))
    return rrb.Tabs(*tabs, name="sim") if tabs else rrb.Spatial3DView(origin=stage_root, name="sim")
