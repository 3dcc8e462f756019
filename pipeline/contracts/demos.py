"""Artifacts of ``ingest``: the demonstrations cut from the logs, as recorded (not yet cleaned).

``demos.npz``: records of :class:`pipeline.processing.segment.Demonstration` (``source`` is the case the log
belongs to, ``index`` the demonstration's position in its log).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pipeline.processing.segment import Demonstration
from pipeline.runtime import artifacts

DEMOS = "demos.npz"


def save(out: Path, demos: Sequence[Demonstration]) -> Path:
    return artifacts.save_records(out / DEMOS, [artifacts.record_of(d) for d in demos])


def load(stage_dir: Path) -> list[Demonstration]:
    return [artifacts.from_record(Demonstration, r) for r in artifacts.load_records(stage_dir / DEMOS)]
