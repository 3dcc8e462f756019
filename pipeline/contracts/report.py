"""Artifacts of ``report``: ``report.md`` and the PNG figures it links, side by side.

The app copies ``report.md`` to the run directory with its figure links pointing into ``report/``.
"""

from __future__ import annotations

from pathlib import Path

REPORT = "report.md"


def figures(stage_dir: Path) -> list[Path]:
    """The figures this run's report made, in name order."""
    return sorted(stage_dir.glob("*.png"))
