"""The ``data`` section of the configuration applied to one recording: how ``ingest`` reads it, and so
how ``python -m pipeline.tools.inspect_logs`` shows what ingest would cut."""

from __future__ import annotations

import dataclasses
from typing import Any

from pipeline.logs.haptic_log import HapticLog, Topics
from pipeline.logs.reader import read_log
from pipeline.logs.sources import Recording

__all__ = ["read_recording", "topics_of"]


def topics_of(data: Any) -> Topics:
    """The topic names of ``data.topics``; ``data`` is the ``data`` section as its schema dataclass,
    :class:`pipeline.config.DataConfig` (typed ``Any`` here, as this layer is below the schema's)."""
    return Topics(**{f.name: getattr(data.topics, f.name) for f in dataclasses.fields(Topics)})


def read_recording(recording: Recording, data: Any) -> HapticLog:
    """One recording read with the ``data`` section's topics and options (a
    :class:`pipeline.config.DataConfig`)."""
    return read_log(
        recording.path,
        topics_of(data),
        button_field=data.button_field,
        on_truncated=data.on_truncated,
        stamp=data.stamp,
        pose_field=data.pose_field,
        frame=data.frame,
        kinematics=data.kinematics,
        msg_paths=list(data.msg_paths),
        position_scale=data.position_scale,
    )
