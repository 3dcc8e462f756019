"""Stage ``ingest``: haptic logs -> segmented demonstrations.

Reads every recording ``data.files`` names (:mod:`pipeline.logs.sources`: files, rosbag2 directories,
globs; each once, each its own case) with the topics of ``data.topics``, cuts each into demonstrations
(button pressed, or motion onset without a button) and keeps those of ``data.cases`` / ``data.demos``.
Artifact: :mod:`pipeline.contracts.demos`.
"""

from __future__ import annotations

import dataclasses
import logging
from pathlib import Path
from typing import TYPE_CHECKING

import rerun as rr
import rerun.blueprint as rrb

from pipeline.contracts import demos as demos_contract
from pipeline.contracts.stage import StageConfig, StageContext
from pipeline.logs.sources import Recording, expand
from pipeline.processing import segment
from pipeline.processing.data_section import read_recording
from pipeline.runtime.errors import DataError
from pipeline.runtime.progress import progress
from pipeline.viz.recording import grouped, log_pen_frames, log_task_frames, log_trace, spatial3d_per_group

if TYPE_CHECKING:  # annotations only: the schema is not the stage's code (its cache key)
    from pipeline.config import DataConfig

log = logging.getLogger(__name__)

ROOT = "/ingest"


def _inputs(data: DataConfig) -> list[Recording]:
    recordings = expand(data.files)
    if data.cases is None:
        return recordings
    wanted = set(data.cases)
    kept = [r for r in recordings if r.case in wanted]
    missing = wanted - {r.case for r in kept}
    if missing:
        raise DataError(
            f"data.cases names {sorted(missing)}, but no recording of data.files is that case; "
            f"the cases are {sorted(r.case for r in recordings)}"
        )
    return kept


def run(ctx: StageContext) -> list[Path]:
    data = ctx.cfg.data
    recordings = _inputs(data)
    kept_demos: list[segment.Demonstration] = []
    for rec in progress(recordings, desc="ingest", unit="log", enabled=ctx.progress):
        hlog = read_recording(rec, data)
        demos = segment.segment(hlog, min_samples=data.min_samples)
        kept = [d for d in demos if data.demos is None or d.index in set(data.demos)]
        log.info(
            "ingest: %s (%s) -> %d demonstrations (%d kept); header stamps - log time = %.3f s",
            rec.path,
            hlog.pose_source,
            len(demos),
            len(kept),
            hlog.clock_offset_s,
        )
        kept_demos += [dataclasses.replace(d, source=rec.case) for d in kept]
    if not kept_demos:
        raise DataError(
            f"no demonstration found in {len(recordings)} recording(s) of data.files={data.files}"
        )
    return [demos_contract.save(ctx.out, kept_demos)]


def demo_entity(source: str, index: int) -> str:
    """``/ingest/<source>/<index>``: one raw demonstration's pen-tip path (its frames under ``pen``)."""
    return f"{ROOT}/{source}/{index}"


def record(rec: rr.RecordingStream, stage_dir: Path, cfg: StageConfig) -> None:
    """``/ingest/<source>/<index>``: the raw pen-tip position over timeline ``time``, and the pen's frame
    along it (``.../pen``) where the log has an orientation."""
    demos = demos_contract.load(stage_dir)
    log_task_frames(rec, ROOT, grouped((d.source, d.position) for d in demos))
    for demo in demos:
        entity = demo_entity(demo.source, demo.index)
        log_trace(rec, entity, demo.t, demo.position, label=f"{demo.source} {demo.index}")
        if demo.orientation is not None:
            log_pen_frames(rec, f"{entity}/pen", demo.position, demo.orientation)


def views(stage_dir: Path, cfg: StageConfig) -> rrb.Container | rrb.View:
    """The raw demonstrations in 3-D (from above when they lie in the z = 0 plane), one sub-tab per
    source when there are several."""
    demos = demos_contract.load(stage_dir) if (stage_dir / demos_contract.DEMOS).exists() else []
    return spatial3d_per_group(
        ROOT, "ingest: raw pen-tip positions (m)", grouped((d.source, d.position) for d in demos)
    )
