"""The rerun recording of a run: ``recording.rrd`` in the run directory.

One application id for the project (:data:`APP_ID`), the run directory's path as the
recording id, so ``rerun runs/**/recording.rrd`` opens every variant side by side without merging them.
Entity roots, one per stage: ``/ingest /align /dmp /idmp /sim /score``; timelines ``time``
(seconds, as a duration) and ``increment`` (the IDMP's m).

Stages may run in separate processes (``stage=grow_idmp`` alone, a DVC stage per process), so the
recording is not appended to while computing: :func:`write_recording` rebuilds it from the artifacts of
every complete stage after each call and moves it into place atomically.  It is therefore always
complete and consistent with the artifacts beside it.  Each stage logs its own entities and declares
its own tab of the blueprint (:class:`Part`); this module knows no stage.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from scipy.spatial.transform import Rotation

from pipeline.geometry.paths import as3d
from pipeline.runtime import artifacts

log = logging.getLogger(__name__)

RECORDING = "recording.rrd"
#: The timeline the viewer opens on (the blueprint's time panel).
OPENING_TIMELINE = "time"
#: The project's rerun application id; the run directory is the recording id.
APP_ID = "idmp"


#: One colour per controller (:class:`pipeline.contracts.runs.Controller`) and per trajectory method
#: (:class:`pipeline.contracts.rollouts.Method`), the same in every tab (RGB).  Keyed by their values,
#: not imported, so the stages that only draw keep their code (and cache key) free of the controllers';
#: tests/pipeline/viz/test_recording_views.py checks every member has its colour.
COLOURS: dict[str, tuple[int, int, int]] = {
    "pd": (31, 119, 180),
    "computed_torque": (255, 127, 14),
    "adaptive_nn": (44, 160, 44),
    "incremental_nn": (214, 39, 40),
    "incremental_nn_scratch": (148, 103, 189),
    "dmp": (140, 86, 75),
    "dmp_plus": (227, 119, 194),
    "dmp_base": (127, 127, 127),
    "dmp_equal_params": (188, 189, 34),
    "idmp": (23, 190, 207),
}
#: Targets, plans, demonstrations: drawn in one neutral colour.
REFERENCE = (200, 200, 200)
_FALLBACK = (
    (174, 199, 232),
    (255, 187, 120),
    (152, 223, 138),
    (255, 152, 150),
    (197, 176, 213),
    (196, 156, 148),
)


def colour(name: str) -> tuple[int, int, int]:
    """The colour of a controller or method (``dmp_plus_global`` takes ``dmp_plus``'s; others a fixed
    one of a small palette chosen by the name, so it is the same in every run)."""
    if name in COLOURS:
        return COLOURS[name]
    for key in sorted(COLOURS, key=len, reverse=True):
        if name.startswith(key):
            return COLOURS[key]
    return _FALLBACK[sum(name.encode()) % len(_FALLBACK)]


def shade(rgb: tuple[int, int, int], f: float) -> tuple[int, int, int]:
    """``rgb`` mixed with white by ``f`` in [0, 1] (envelope bounds, further joints)."""
    return tuple(int(round(c + (255 - c) * f)) for c in rgb)  # type: ignore[return-value]


def top_down(points: np.ndarray) -> rrb.archetypes.EyeControls3D:
    """A 3-D camera looking straight down ``-z`` at the centre of ``points`` (planar tasks), ``+y`` up."""
    lo, hi = _extent(points)
    centre = (lo + hi) / 2
    extent = float(max(np.max(hi - lo), 1e-3))
    return rrb.archetypes.EyeControls3D(
        kind=rrb.components.Eye3DKind.Orbital,
        position=[float(centre[0]), float(centre[1]), float(centre[2]) + 1.6 * extent],
        look_target=[float(v) for v in centre],
        eye_up=[0.0, 1.0, 0.0],
    )


#: Where an oblique camera looks from, relative to the scene's centre, per its extent: in front
#: (-y), to the right (+x) and above (+z), so that a path over obstacles is seen with its heights.
OBLIQUE = np.array([0.5, -1.0, 0.6])


def framing(points: np.ndarray) -> rrb.archetypes.EyeControls3D:
    """A 3-D camera framed on ``points``: :func:`top_down` for planar ones, else an oblique view of
    their centre from :data:`OBLIQUE`, ``+z`` up (the viewer's own default frames its whole scene,
    which for a growing rollout is often a part of it)."""
    if is_planar(points):
        return top_down(points)
    lo, hi = _extent(points)
    centre = (lo + hi) / 2
    extent = float(max(np.max(hi - lo), 1e-3))
    position = centre + 1.8 * extent * OBLIQUE / np.linalg.norm(OBLIQUE)
    return rrb.archetypes.EyeControls3D(
        kind=rrb.components.Eye3DKind.Orbital,
        position=[float(v) for v in position],
        look_target=[float(v) for v in centre],
        eye_up=[0.0, 0.0, 1.0],
    )


def is_planar(points: np.ndarray) -> bool:
    """Positions in (about) the z = 0 plane: 2-D skills, or 3-D ones whose z spans under 5 % of their
    extent in x and y (a pen pressed on the writing plane)."""
    p = np.asarray(points, dtype=float)
    if p.shape[-1] < 3 or len(p) == 0:
        return True
    span = np.ptp(p, axis=0)
    return bool(span[2] <= 0.05 * max(span[0], span[1], 1e-9))


def spatial3d(origin: str, name: str, paths: Sequence[np.ndarray]) -> rrb.Spatial3DView:
    """A 3-D view of ``origin`` framed on ``paths`` (:func:`framing`): seen from above when every path
    lies in the z = 0 plane, obliquely otherwise."""
    pts = [as3d(p) for p in paths if len(p)]
    eye = planar_eye(pts) or (framing(np.vstack(pts)) if pts else None)
    return rrb.Spatial3DView(origin=origin, name=name, eye_controls=eye)


def planar_eye(paths: Sequence[np.ndarray]) -> rrb.archetypes.EyeControls3D | None:
    """:func:`top_down` on ``paths`` when there are some and every one lies in the z = 0 plane, else
    None."""
    pts = [as3d(p) for p in paths if len(p)]
    return top_down(np.vstack(pts)) if pts and all(is_planar(p) for p in pts) else None


def spatial3d_per_group(
    root: str, name: str, groups: Mapping[str, Sequence[np.ndarray]]
) -> rrb.Tabs | rrb.Spatial3DView:
    """:func:`spatial3d` of ``root``; with several groups (sources, cases: ``root/<group>``), one sub-tab
    per group, so that one is seen at a time rather than all tangled in one view."""
    if len(groups) <= 1:
        return spatial3d(root, name, [p for paths in groups.values() for p in paths])
    return rrb.Tabs(*[spatial3d(f"{root}/{g}", g, paths) for g, paths in groups.items()], name=name)


#: The viewer's budget of points per drawn trajectory: longer ones are decimated evenly (the last point
#: kept) for the recording only; the artifacts keep every sample.
MAX_POINTS = 150
#: The budget of each of a sequence of whole paths (a rollout at every increment): a sweep of 30
#: increments of 60 skills is 1,800 paths, so each gets fewer points than a single trajectory.
MAX_POINTS_PER_STEP = 80


def decimated(n: int, budget: int = MAX_POINTS) -> np.ndarray:
    """Indices of at most ``budget`` (+1) of ``n`` samples, evenly spaced, first and last included."""
    step = max(1, -(-n // budget))
    idx = np.arange(0, n, step)
    return idx if n == 0 or idx[-1] == n - 1 else np.append(idx, n - 1)


def log_trace(
    rec: rr.RecordingStream,
    entity: str,
    t: np.ndarray,
    x: np.ndarray,
    rgb: tuple[int, int, int] | None = None,
    label: str | None = None,
) -> None:
    """A trajectory: the moving point over timeline ``time`` plus its whole path as a static strip, both
    at most :data:`MAX_POINTS` samples; ``label`` names the path on hover (3-D views have no legend)."""
    t = np.asarray(t, dtype=float)
    p = as3d(x)
    keep = decimated(len(t))
    t, p = t[keep] - t[0], p[keep]
    if rgb is not None:
        rec.log(entity, rr.Points3D.from_fields(colors=[rgb]), static=True)
    rec.send_columns(
        entity,
        indexes=[rr.TimeColumn("time", duration=t)],
        columns=rr.Points3D.columns(positions=p),
    )
    # on hover: many demonstrations of one shape would stack their labels at its centre
    log_path(rec, f"{entity}/path", p, rgb, label, show_label=False)


#: Pen frames drawn along a demonstration, and the length of their axes (m).
PEN_FRAMES, PEN_AXIS = 10, 0.003


def log_pen_frames(rec: rr.RecordingStream, entity: str, x: np.ndarray, quaternion: np.ndarray) -> None:
    """The pen's frame (x red, y green, z blue: quaternions ``(x, y, z, w)``) at a few points of a path."""
    keep = decimated(len(x), PEN_FRAMES)
    axes = Rotation.from_quat(np.asarray(quaternion, float)[keep]).as_matrix() * PEN_AXIS  # (K, 3, 3)
    origins = np.repeat(as3d(x)[keep], 3, axis=0)
    vectors = axes.transpose(0, 2, 1).reshape(-1, 3)  # the columns: each frame's x, y and z axis
    colors = np.tile([[220, 50, 50], [50, 170, 50], [50, 90, 220]], (len(keep), 1))
    arrows = rr.Arrows3D(origins=origins, vectors=vectors, colors=colors, radii=[-0.75])  # thin: UI points
    rec.log(entity, arrows, static=True)


def log_path(
    rec: rr.RecordingStream,
    entity: str,
    x: np.ndarray,
    rgb: tuple[int, int, int] | None = None,
    label: str | None = None,
    *,
    radius: float | None = None,
    show_label: bool | None = None,
) -> None:
    """A trajectory as a static strip only (targets, references), at most :data:`MAX_POINTS` samples,
    ``label`` drawn beside it (``show_label=False``: on hover only), ``radius`` its line's (m)."""
    p = as3d(x)
    p = p[decimated(len(p))]
    strip = rr.LineStrips3D(
        [p],
        colors=None if rgb is None else [rgb],
        labels=None if label is None else [label],
        radii=None if radius is None else [radius],
        show_labels=show_label,
    )
    rec.log(entity, strip, static=True)


def _extent(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper corner of ``points`` drawn in 3-D."""
    p = as3d(np.asarray(points, dtype=float).reshape(-1, np.asarray(points).shape[-1]))
    return p.min(axis=0), p.max(axis=0)


def log_task_frame(rec: rr.RecordingStream, entity: str, points: np.ndarray) -> None:
    """The task frame's axes (x red, y green, z blue) at its origin, a fifth of ``points``' extent long,
    static: a 3-D view of the trajectories shows where and how they lie in the task frame."""
    lo, hi = _extent(points)
    length = 0.2 * float(max(np.max(hi - lo), 1e-3))
    rec.log(entity, rr.TransformAxes3D(axis_length=length), static=True)


def grouped(pairs: Iterable[tuple[str, np.ndarray]]) -> dict[str, list[np.ndarray]]:
    """``(group, path)`` pairs as ``{group: [paths]}``, the groups in the order they first appear."""
    out: dict[str, list[np.ndarray]] = {}
    for group, path in pairs:
        out.setdefault(group, []).append(path)
    return out


def log_task_frames(rec: rr.RecordingStream, root: str, groups: Mapping[str, Sequence[np.ndarray]]) -> None:
    """:func:`log_task_frame` under each group of paths, ``<root>/<group>/task_frame``: each sub-tab of
    :func:`spatial3d_per_group` shows the task frame's axes beside its paths."""
    for group, paths in groups.items():
        if any(len(p) for p in paths):
            log_task_frame(rec, f"{root}/{group}/task_frame", np.vstack([as3d(p) for p in paths if len(p)]))


#: The writing plane's colour: translucent, so the paths on it stay visible from below and above.
PLANE_RGBA = (150, 170, 200, 60)


def log_writing_plane(rec: rr.RecordingStream, entity: str, points: np.ndarray, margin: float = 0.15) -> None:
    """The writing plane ``z = 0`` under ``points`` (a flat box ``margin`` of their extent wider), static."""
    lo, hi = _extent(points)
    pad = margin * float(max(np.max(hi[:2] - lo[:2]), 1e-3))
    centre = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0]
    half = [(hi[0] - lo[0]) / 2 + pad, (hi[1] - lo[1]) / 2 + pad, 0.0]
    rec.log(
        entity,
        rr.Boxes3D(
            centers=[centre],
            half_sizes=[half],
            colors=[PLANE_RGBA],
            fill_mode=rr.components.FillMode.Solid,
        ),
        static=True,
    )


def _indexes(timeline: str, index: np.ndarray, also_time: bool) -> list[rr.TimeColumn]:
    seq = np.asarray(index, dtype=np.int64)
    out = [rr.TimeColumn(timeline, sequence=seq)]
    if also_time and timeline != "time":  # step k at k seconds, so the view opening on `time` shows it
        out.append(rr.TimeColumn("time", duration=seq.astype(float)))
    return out


def log_series(
    rec: rr.RecordingStream,
    entity: str,
    timeline: str,
    index: np.ndarray,
    values: np.ndarray,
    *,
    also_time: bool = False,
) -> None:
    """A scalar series over a sequence timeline (e.g. the error per increment); ``also_time``: step k
    also at k seconds on ``time``."""
    rec.send_columns(
        entity,
        indexes=_indexes(timeline, index, also_time),
        columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)),
    )


def log_strips_over(
    rec: rr.RecordingStream,
    entity: str,
    timeline: str,
    index: np.ndarray,
    paths: np.ndarray,
    *,
    also_time: bool = False,
) -> None:
    """One whole path per step of a sequence timeline (the rollout at every increment m), each at most
    :data:`MAX_POINTS_PER_STEP` samples."""
    strips = [as3d(path)[decimated(len(path), MAX_POINTS_PER_STEP)] for path in paths]
    rec.send_columns(
        entity,
        indexes=_indexes(timeline, index, also_time),
        columns=rr.LineStrips3D.columns(strips=strips).partition([1] * len(strips)),
    )


@dataclass(frozen=True)
class Part:
    """What one complete stage contributes to the recording.

    Attributes
    ----------
    record : callable
        ``record(rec)`` logs the stage's entities.
    view : rerun blueprint container or view
        The stage's tab.
    root : str
        The stage's entity root (``/ingest``, ...).
    """

    record: Callable[[rr.RecordingStream], None]
    view: Any
    root: str


def write_recording(
    run_dir: Path,
    recording_id: str,
    parts: Sequence[Part],
    name: str | None = None,
) -> Path:
    """Rebuild ``run_dir/recording.rrd`` from the parts of the complete stages, one tab each.

    ``name`` is the recording's name in the viewer's list (the experiment and variant), so that
    recordings opened together are told apart by what they ran, not by their start time.
    """
    started = time.perf_counter()
    rec = rr.RecordingStream(APP_ID, recording_id=recording_id)
    target = run_dir / RECORDING
    with artifacts.atomic_path(target) as tmp:
        # The file sink is attached first, so everything logged below is streamed into it.
        rec.save(os.fspath(tmp))
        if name:
            rec.send_recording_name(name)
        for part in parts:
            part.record(rec)
        # Every tab's content is on `time` (increment-based content is logged there too): open on it.
        blueprint = rrb.Blueprint(
            rrb.Tabs(*[p.view for p in parts]),
            rrb.TimePanel(timeline=OPENING_TIMELINE),
            collapse_panels=False,
        )
        rec.send_blueprint(blueprint, make_active=False, make_default=True)
        rec.flush()
        rec.disconnect()  # finalises the file (footer and manifest)
    log.info(
        "recording: %s (%s): %.1f MB in %.2f s",
        target,
        ", ".join(p.root for p in parts) or "empty",
        target.stat().st_size / 1e6,
        time.perf_counter() - started,
    )
    return target


__all__ = [
    "APP_ID",
    "COLOURS",
    "MAX_POINTS",
    "MAX_POINTS_PER_STEP",
    "decimated",
    "OPENING_TIMELINE",
    "REFERENCE",
    "colour",
    "is_planar",
    "shade",
    "spatial3d",
    "planar_eye",
    "spatial3d_per_group",
    "top_down",
    "framing",
    "RECORDING",
    "Part",
    "as3d",
    "log_path",
    "log_series",
    "log_strips_over",
    "log_pen_frames",
    "log_task_frame",
    "log_task_frames",
    "grouped",
    "log_writing_plane",
    "PLANE_RGBA",
    "log_trace",
    "write_recording",
]
