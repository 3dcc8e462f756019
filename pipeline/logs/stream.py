"""What every log format is read into: a recording's topics as streams of serialised messages.

A lab's recording may be one ``.mcap`` file, a rosbag2 directory (``metadata.yaml`` and split files in
MCAP or sqlite3 storage), a lone ``.db3`` or a ROS 1 ``.bag`` (:mod:`pipeline.logs.bags` opens them).
Whatever the format, the rest of the package sees a :class:`BagData`: per topic a :class:`TopicStream`
holding the messages in file order with their log times, and a ``decode`` that turns one serialised
message into an object with attribute access (``msg.pose.position.x``).  Decoding is left to the
consumer, so that a hot topic (PoseStamped at 1 kHz) can take a vectorised path over ``raw`` and the
topics nobody asked for are never decoded.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["BagData", "TopicStream", "normalise_msgtype"]


def normalise_msgtype(name: str) -> str:
    """``pkg/msg/Name`` for a type spelt the ROS 1 way (``pkg/Name``) or the ROS 2 way."""
    parts = name.strip().split("/")
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    return name.strip()


@dataclass
class TopicStream:
    """One topic's messages, serialised, in the order the files hold them.

    Attributes
    ----------
    topic : str
        The topic name.
    msgtype : str
        The message type, always ``pkg/msg/Name`` (:func:`normalise_msgtype`); the JSON sample
        schema's name for JSON topics.
    encoding : str
        ``cdr``, ``ros1`` or ``json``.
    log_time : ndarray of int64, (N,)
        The recorder's receive time of each message, ns (the one clock every topic shares).
    raw : list of bytes
        The serialised messages, in file order (split files in their order), never re-sorted: a
        clock going backwards must stay visible.
    decode : callable
        ``decode(raw[i])`` -> the message as an object with attribute access.  Raises
        :class:`pipeline.runtime.errors.DataError` naming the file, topic and type when it cannot.
    definition : str
        The message definition text used (``ros2msg``/``msg``), ``""`` when not known.
    """

    topic: str
    msgtype: str
    encoding: str
    log_time: np.ndarray
    raw: list[bytes]
    decode: Callable[[bytes], Any]
    definition: str = ""

    def __len__(self) -> int:
        return len(self.raw)

    def messages(self) -> list[Any]:
        """Every message decoded, in file order."""
        return [self.decode(r) for r in self.raw]


@dataclass
class BagData:
    """The topics of one recording, as far as it could be read.

    Attributes
    ----------
    path : str
        The file or directory the user named.
    files : list of str
        The files read, in order (a rosbag2 directory's splits).
    format : str
        ``mcap``, ``rosbag2-mcap``, ``rosbag2-sqlite3``, ``db3`` or ``rosbag1``.
    topics : dict
        Topic name -> :class:`TopicStream`, for every topic in the recording (only the streams of the
        topics asked for need hold messages; the others may be empty with their type known).
    counts : dict
        Topic name -> number of messages in the recording (known for every topic, read or not).
    broken : str or None
        Why reading stopped early (a truncation that was salvaged), naming the file and byte offset;
        ``None`` for a whole recording.
    metadata : dict
        Free-form facts of the container (e.g. rosbag2's ``ros_distro``), for ``inspect``.
    """

    path: str
    files: list[str]
    format: str
    topics: dict[str, TopicStream] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    broken: str | None = None
    metadata: dict[str, Any] = field(default_factory=dict)

    def types(self) -> dict[str, str]:
        """Topic -> message type, for error messages that list what the recording has."""
        return {name: s.msgtype for name, s in self.topics.items()}
