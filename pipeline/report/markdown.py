"""Markdown pieces of the report: numbers, tables, and the figure links of the run-directory copy."""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

#: What a table shows for a value that is missing (or NaN): not a number that could be misread.
MISSING = "–"


class Section(NamedTuple):
    """A part of ``report.md`` and the figures it links (written beside ``report.md``)."""

    text: str
    figures: list[Path]


def fmt(v: float | None) -> str:
    """A number for a table: 4 significant digits, integers as integers, :data:`MISSING` for none/NaN.

    Four digits are enough to compare methods and keep the tables narrow; ``scores.csv`` holds the
    exact values.
    """
    if v is None or (isinstance(v, (float, np.floating)) and np.isnan(v)):
        return MISSING
    if float(v).is_integer() and abs(v) < 1e6:
        return str(int(v))
    return f"{v:.4g}"


def md_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A GitHub-flavoured Markdown table; strings are shown as they are, numbers through :func:`fmt`."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(c if isinstance(c, str) else fmt(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def yes_no(ok: bool | None) -> str:
    """A check's verdict in a table cell: a failed check stands out in bold, an unknown one is missing."""
    if ok is None:
        return MISSING
    return "yes" if ok else "**no**"


def relocate(markdown: str, prefix: str) -> str:
    """The report with its relative figure links prefixed.

    ``report.md`` links the PNGs beside it; the app's copy in the run directory must point into
    ``report/``.  Absolute paths and URLs are left alone.
    """
    return re.sub(r"\]\((?!https?:|/)([^)]+\.png)\)", lambda m: f"]({prefix}{m.group(1)})", markdown)
