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
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from pipeline import artifacts

log = logging.getLogger(__name__)

RECORDING = "recording.rrd"
#: The project's rerun application id; the run directory is the recording id.
APP_ID = "idmp"


def as3d(x: np.ndarray) -> np.ndarray:
    """Positions as (T, 3): planar skills (LASA, letters) are drawn in the z = 0 plane."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    if x.shape[1] >= 3:
        return x[:, :3]
    return np.hstack([x, np.zeros((x.shape[0], 3 - x.shape[1]))])


def log_trace(rec: rr.RecordingStream, entity: str, t: np.ndarray, x: np.ndarray) -> None:
    """A trajectory: the moving point over timeline ``time`` plus its whole path as a static strip."""
    t = np.asarray(t, dtype=float)
    p = as3d(x)
    rec.send_columns(
        entity,
        indexes=[rr.TimeColumn("time", duration=t - t[0])],
        columns=rr.Points3D.columns(positions=p),
    )
    rec.log(f"{entity}/path", rr.LineStrips3D([p]), static=True)


def log_path(rec: rr.RecordingStream, entity: str, x: np.ndarray) -> None:
    """A trajectory as a static strip only (targets, references)."""
    rec.log(entity, rr.LineStrips3D([as3d(x)]), static=True)


def log_series(
    rec: rr.RecordingStream, entity: str, timeline: str, index: np.ndarray, values: np.ndarray
) -> None:
    """A scalar series over a sequence timeline (e.g. the error per increment)."""
    rec.send_columns(
        entity,
        indexes=[rr.TimeColumn(timeline, sequence=np.asarray(index, dtype=np.int64))],
        columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)),
    )


def log_strips_over(
    rec: rr.RecordingStream, entity: str, timeline: str, index: np.ndarray, paths: np.ndarray
) -> None:
    """One whole path per step of a sequence timeline (the rollout at every increment m)."""
    strips = [as3d(path) for path in paths]
    rec.send_columns(
        entity,
        indexes=[rr.TimeColumn(timeline, sequence=np.asarray(index, dtype=np.int64))],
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


def write_recording(run_dir: Path, recording_id: str, parts: Sequence[Part]) -> Path:
    """Rebuild ``run_dir/recording.rrd`` from the parts of the complete stages, one tab each."""
    rec = rr.RecordingStream(APP_ID, recording_id=recording_id)
    target = run_dir / RECORDING
    blueprint = rrb.Blueprint(rrb.Tabs(*[p.view for p in parts]), collapse_panels=False)
    with artifacts.atomic_path(target) as tmp:
        # The file sink is attached first, so everything logged below is streamed into it.
        rec.save(os.fspath(tmp), default_blueprint=blueprint)
        for part in parts:
            part.record(rec)
        rec.flush()
        rec.disconnect()  # finalises the file (footer and manifest)
    log.info("recording: %s (%s)", target, ", ".join(p.root for p in parts) or "empty")
    return target


__all__ = [
    "APP_ID",
    "RECORDING",
    "Part",
    "as3d",
    "log_path",
    "log_series",
    "log_strips_over",
    "log_trace",
    "write_recording",
]
