"""The ``data`` section of the configuration applied to one recording: how ``ingest`` reads it, and so
how ``python -m pipeline.tools.inspect_logs`` shows what ingest would cut."""

from __future__ import annotations

from omegaconf import DictConfig

from pipeline.logs.haptic_log import HapticLog, Topics
from pipeline.logs.reader import read_log
from pipeline.logs.sources import Recording

__all__ = ["read_recording", "topics_of"]


def topics_of(data: DictConfig) -> Topics:
    """The topic names of ``data.topics``."""
    return Topics(**{k: data.topics[k] for k in ("pose", "button", "wrench", "joints")})


def read_recording(recording: Recording, data: DictConfig) -> HapticLog:
    """One recording read with the ``data`` section's topics and options."""
    return read_log(
        recording.path,
        topics_of(data),
        button_field=data.button_field,
        on_truncated=str(data.on_truncated),
        stamp=str(data.stamp),
        pose_field=data.pose_field,
        frame=data.frame,
        kinematics=data.kinematics,
        msg_paths=list(data.msg_paths),
        position_scale=data.position_scale,
    )
