"""The reader's modes: where a sample's time comes from, and what to do with a truncated file.

They are the values of ``data.stamp`` and ``data.on_truncated`` (:mod:`pipeline.config.schema` types
those fields with these enums).  The public entry points (:func:`pipeline.logs.reader.read_log`,
:func:`pipeline.logs.bags.open_bag`) take a member or its string value and convert it once, with
:func:`as_mode`; everything below them compares members.
"""

from __future__ import annotations

import enum
from typing import TypeVar

__all__ = ["OnTruncated", "StampSource", "as_mode"]


class StampSource(enum.StrEnum):
    """Where a sample's time comes from: its message's ``header.stamp`` or the recorder's log time."""

    header = "header"
    log = "log"


class OnTruncated(enum.StrEnum):
    """What ingest does with a truncated MCAP file (a device that lost power mid-recording)."""

    salvage = "salvage"
    refuse = "refuse"


Mode = TypeVar("Mode", bound=enum.StrEnum)


def as_mode(kind: type[Mode], value: Mode | str, name: str) -> Mode:
    """``value`` as a member of ``kind``; ``name`` is the parameter a wrong value is reported under.

    Raises
    ------
    ValueError
        ``value`` is no member's value (``stamp must be 'header' or 'log', got 'device'``).
    """
    try:
        return kind(value)
    except ValueError:
        allowed = " or ".join(repr(m.value) for m in kind)
        raise ValueError(f"{name} must be {allowed}, got {value!r}") from None
