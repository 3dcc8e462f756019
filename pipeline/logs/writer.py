"""Write a :class:`HapticLog` as a rosbag2-style (CDR) or JSON MCAP file, deterministically.

Used by :mod:`pipeline.datagen.make_data` to make ``data/`` and by the tests to make good and bad files.
Determinism is the point: no wall clock is read and messages are ordered by ``(stamp, kind)``,
so the same log gives the same bytes and ``data/`` can be checked by DVC and by ``cmp``.  The
message payloads come from :mod:`pipeline.logs.cdr` and :mod:`pipeline.logs.json_codec`.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import IO

import numpy as np
from mcap.writer import CompressionType, IndexType
from mcap.writer import Writer as McapWriter

from pipeline.logs.cdr import MSGDEFS, encode_pose_cdr, ros2_encoder
from pipeline.logs.haptic_log import (
    BOOL,
    JOINT_STATE,
    POSE_STAMPED,
    WRENCH_STAMPED,
    HapticLog,
    Topics,
    stamp_dict,
)
from pipeline.logs.json_codec import (
    HAPTIC_SAMPLE_SCHEMA,
    HAPTIC_SAMPLE_SCHEMA_NAME,
    SCHEMA_ENCODING,
    button_states,
    encode_samples,
)

__all__ = ["write_log"]

_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
# The Header record's ``library``: the name of the module that first wrote data/, kept so that the
# files stay byte-identical to the committed (DVC-checked) ones.  Changing it rewrites every log.
_LIBRARY = "idmp pipeline.mcap_io"

#: A message to write: (log_time, kind, channel id, payload); ``kind`` orders same-time messages,
#: pose first, then button, wrench, joints.
_Out = tuple[int, int, int, bytes]


def write_log(
    path: str | Path,
    log: HapticLog,
    topics: Topics = Topics(),
    *,
    encoding: str = "cdr",
    button_field: str = "data",
    frame_id: str = "phantom_base",
    metadata: dict[str, dict[str, str]] | None = None,
    compression: str = "zstd",
    chunk_size: int = 128 * 1024,
) -> None:
    """Write a log as a rosbag2-style (``encoding="cdr"``) or JSON (``encoding="json"``) MCAP.

    Deterministic: every ``log_time``/``publish_time`` is the sample's stamp
    (``log.time_origin_ns + round(t * 1e9)``) -- or its ``log_t`` when the log has its own log clock
    -- and the button's events are on the log clock; no wall clock is read, so the same log gives the
    same bytes.  Pose orientation is written as the identity (the log holds positions only).
    Chunks carry CRCs, the data section a CRC, the summary chunk indexes and statistics; there are
    no per-message index records (16 uncompressed bytes a message; readers do not need them).

    Parameters
    ----------
    path : str or Path
        Output file (parents are created).
    log : HapticLog
        The samples; ``force``/``joints`` are written when present and their topic is set
        (``force`` always goes into JSON samples).
    topics : Topics
        Topic names.
    encoding : {"cdr", "json"}
        ROS 2 messages with ``ros2msg`` schemas, or one :data:`HAPTIC_SAMPLE_SCHEMA` message per sample.
    button_field : str
        JSON only: the key under ``buttons`` holding the button state.
    frame_id : str
        ``header.frame_id`` of the stamped messages.
    metadata : dict, optional
        MCAP metadata records ``{name: {key: value}}`` (e.g. where the data came from).
    compression : {"zstd", "lz4", "none"}
        Chunk compression.
    chunk_size : int
        Chunk size in bytes; small chunks lose less to a truncation.
    """
    if encoding not in ("cdr", "json"):
        raise ValueError(f"encoding must be 'cdr' or 'json', got {encoding!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    stamps = log.time_origin_ns + np.round(np.asarray(log.t, float) * 1e9).astype(np.int64)
    log_origin = log.time_origin_ns if log.log_origin_ns is None else log.log_origin_ns
    log_times = stamps if log.log_t is None else log_origin + _ns(log.log_t)
    bstamps = log_origin + _ns(log.button_t)  # the button is on the log clock
    pressed = np.asarray(log.button_pressed, bool)
    position = np.asarray(log.position, float)
    with open(path, "wb") as fh:
        w = _start(fh, encoding, compression, chunk_size)
        if encoding == "json":
            schema = json.dumps(HAPTIC_SAMPLE_SCHEMA, sort_keys=True).encode()
            sid = w.register_schema(HAPTIC_SAMPLE_SCHEMA_NAME, SCHEMA_ENCODING, schema)
            cid = w.register_channel(topics.pose, "json", sid)
            state = button_states(stamps, bstamps, pressed)
            if log.joints is not None:
                warnings.warn(
                    f"{path}: the JSON sample schema has no joints; joints not written", stacklevel=2
                )
            payloads = encode_samples(
                stamps,
                position,
                log.force,
                state,
                frame_id=frame_id,
                button_field=button_field if topics.button else None,
            )
            out: list[_Out] = [(int(s), 0, cid, d) for s, d in zip(log_times, payloads)]
        else:
            out = _cdr_messages(w, log, topics, stamps, log_times, bstamps, pressed, position, frame_id)
        _add_in_time_order(w, out)
        for name, data in (metadata or {}).items():
            w.add_metadata(name, data)
        w.finish()


def _ns(seconds: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(seconds, float) * 1e9).astype(np.int64)


def _start(fh: IO[bytes], encoding: str, compression: str, chunk_size: int) -> McapWriter:
    """An MCAP writer on ``fh`` with CRCs on and per-message indexes off, its header written.

    No per-message index records: 16 uncompressed bytes a message, and nothing here (nor mcap's
    Python readers) needs them; chunk indexes and statistics are kept.
    """
    w = McapWriter(
        fh,
        chunk_size=chunk_size,
        compression=_COMPRESSION[compression],
        index_types=IndexType.ALL & ~IndexType.MESSAGE,
        enable_crcs=True,
        enable_data_crcs=True,
    )
    w.start(profile="ros2" if encoding == "cdr" else "", library=_LIBRARY)
    return w


def _ros2_channel(w: McapWriter, topic: str, type_name: str) -> int:
    """Register the ``ros2msg`` schema of ``type_name`` and a ``cdr`` channel on ``topic``."""
    sid = w.register_schema(type_name, "ros2msg", MSGDEFS[type_name].encode())
    return w.register_channel(topic, "cdr", sid)


def _cdr_messages(
    w: McapWriter,
    log: HapticLog,
    topics: Topics,
    stamps: np.ndarray,
    log_times: np.ndarray,
    bstamps: np.ndarray,
    pressed: np.ndarray,
    position: np.ndarray,
    frame_id: str,
) -> list[_Out]:
    """Register the ROS 2 channels the log fills and encode their messages (unsorted)."""
    cid = _ros2_channel(w, topics.pose, POSE_STAMPED)
    poses = encode_pose_cdr(stamps, position, frame_id)
    out: list[_Out] = [(int(s), 0, cid, d) for s, d in zip(log_times, poses)]
    if topics.button and len(bstamps):
        bid, enc = _ros2_channel(w, topics.button, BOOL), ros2_encoder(BOOL)
        out.extend((int(s), 1, bid, enc({"data": bool(p)})) for s, p in zip(bstamps, pressed))
    if topics.wrench and log.force is not None:
        wid = _ros2_channel(w, topics.wrench, WRENCH_STAMPED)
        out.extend(
            _wrench_messages(wid, ros2_encoder(WRENCH_STAMPED), stamps, log_times, log.force, frame_id)
        )
    if topics.joints and log.joints is not None:
        jid = _ros2_channel(w, topics.joints, JOINT_STATE)
        out.extend(
            _joint_messages(jid, ros2_encoder(JOINT_STATE), stamps, log_times, log.joints, log.joint_names)
        )
    return out


def _wrench_messages(
    wid: int, enc: Callable, stamps: np.ndarray, log_times: np.ndarray, force: np.ndarray, frame_id: str
) -> list[_Out]:
    """WrenchStamped messages of the force samples (torque zero: the log holds forces only)."""
    zero = {"x": 0.0, "y": 0.0, "z": 0.0}
    out: list[_Out] = []
    for s, lt, f in zip(stamps, log_times, np.asarray(force, float)):
        msg = {
            "header": {"stamp": stamp_dict(s), "frame_id": frame_id},
            "wrench": {"force": dict(zip("xyz", map(float, f))), "torque": zero},
        }
        out.append((int(lt), 2, wid, enc(msg)))
    return out


def _joint_messages(
    jid: int,
    enc: Callable,
    stamps: np.ndarray,
    log_times: np.ndarray,
    joints: np.ndarray,
    names: tuple[str, ...],
) -> list[_Out]:
    """JointState messages of the joint samples (positions only; velocity and effort empty)."""
    out: list[_Out] = []
    for s, lt, q in zip(stamps, log_times, np.asarray(joints, float)):
        msg = {
            "header": {"stamp": stamp_dict(s), "frame_id": ""},
            "name": list(names),
            "position": q.tolist(),
            "velocity": [],
            "effort": [],
        }
        out.append((int(lt), 3, jid, enc(msg)))
    return out


def _add_in_time_order(w: McapWriter, out: list[_Out]) -> None:
    """Add the messages sorted by ``(log_time, kind)``, numbering each channel's from 0."""
    out.sort(key=lambda r: (r[0], r[1]))
    seq: dict[int, int] = {}
    for log_time, _, ch, data in out:
        seq[ch] = seq.get(ch, -1) + 1
        w.add_message(ch, log_time=log_time, data=data, publish_time=log_time, sequence=seq[ch])
