"""Stage ``report``, the last: ``report.md`` and the PNG figures it links, from every artifact above.

A thin wrapper over :func:`pipeline.report.build.build` (what is written, and why, is documented
there).  The checks of the paper's claims are not computed here: the ``score`` stage puts them into
``scores.csv`` and the report reads them.  The app copies ``report.md`` to the run directory.
Artifacts: :mod:`pipeline.contracts.report`.
"""

from __future__ import annotations

from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb

from pipeline.contracts.report import figures
from pipeline.contracts.stage import StageConfig, StageContext
from pipeline.report.build import build

ROOT = "/report"


def run(ctx: StageContext) -> list[Path]:
    # The run directory is the stage directory's parent (its .hydra/ holds the overrides).
    return build(ctx.cfg, ctx.inputs, ctx.out, ctx.out.parent)


def record(rec: rr.RecordingStream, stage_dir: Path, cfg: StageConfig) -> None:
    """``/report/<figure>``: every PNG as an encoded image (the file's bytes: small), static.

    report.md itself stays out of the recording: it names the command line and the git state, which
    differ between two runs of one config whose recordings ``rerun rrd compare`` must find equal.
    """
    for png in figures(stage_dir):
        rec.log(f"{ROOT}/{png.stem}", rr.EncodedImage(path=png), static=True)


def views(stage_dir: Path, cfg: StageConfig) -> rrb.Container | rrb.View:
    """The report's tab: one sub-tab per figure this run made (an experiment draws only its own), so
    each is seen whole at the viewer's size rather than as a thumbnail in a grid."""
    return rrb.Tabs(
        *[rrb.Spatial2DView(origin=f"{ROOT}/{p.stem}", name=p.stem) for p in figures(stage_dir)],
        name="report",
    )
