"""Open a recording in any form a lab records it into one :class:`~pipeline.logs.stream.BagData`.

The forms, and how each is read:

* ``.mcap`` -- :func:`pipeline.logs.scan.scan_file` (one CRC-validated pass; a truncation is salvaged
  or refused as ``on_truncated`` says).  ``cdr`` channels with a ``ros2msg`` schema decode through
  mcap-ros2-support (:func:`pipeline.logs.cdr.ros2_decoder`); ``ros2idl``/empty schemas, ``ros1``
  channels and ``json`` channels through :mod:`pipeline.logs.typestore`.  Format ``mcap``.
* a rosbag2 directory -- ``metadata.yaml`` gives the storage (``mcap`` or ``sqlite3``) and the split
  files' order (``relative_file_paths``); the splits are read in that order as one recording.
  Formats ``rosbag2-mcap`` and ``rosbag2-sqlite3``.  A split broken by a truncation ends the
  recording there (the later splits are not read, and the warning says so).  Per-message zstd
  compression is undone; whole-file compression is refused.  A directory without ``metadata.yaml``
  is refused, naming its split files: their order is unknown, and guessing it from file names
  (``_9`` before ``_10``?) could silently reorder a recording.
* a lone ``.db3`` -- Python's :mod:`sqlite3` on the rosbag2 tables (``topics``, ``messages`` in
  message-id order, ``message_definitions`` where Iron or later wrote it).  Format ``db3``.  A
  damaged database is refused: sqlite cannot say which rows before the damage are whole.
* a ROS 1 ``.bag`` -- :class:`rosbags.rosbag1.Reader` for the index and connections (each carries its
  definition); messages are read in file order (chunk, then offset in it), not rosbags' time order.
  Format ``rosbag1``, encoding ``ros1``.  An unindexed or cut bag is refused (``rosbag reindex``).

Messages stay in file order: a topic spread over several files is concatenated in file order; a
topic spread over several MCAP channels is merged by log time, stably (the scan keeps each channel's
messages in file order but not their positions, so a channel's own order is kept exactly and ties go
to the lower channel id).  Every failure is a :class:`DataError` naming the file, and the topic,
type and message where known.
"""

from __future__ import annotations

import functools
import heapq
import os
import sqlite3
import warnings
from collections.abc import Callable, Iterable, Sequence
from contextlib import closing
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path, PurePath
from typing import Any

import numpy as np
import yaml
import zstandard
from mcap.records import Schema
from rosbags.rosbag1 import Reader as Rosbag1Reader
from rosbags.rosbag1.reader import Header, RecordType, read_bytes, read_uint32

from pipeline.logs.cdr import ros2_decoder
from pipeline.logs.modes import OnTruncated, as_mode
from pipeline.logs.scan import TopicMessages, scan_file
from pipeline.logs.stream import BagData, TopicStream, normalise_msgtype
from pipeline.logs.typestore import Decoder, decoder_for
from pipeline.runtime.errors import DataError

__all__ = ["FORMS", "open_bag"]

#: The forms of a recording, for error messages.
FORMS = "an .mcap file, a rosbag2 directory (with metadata.yaml), a .db3 file or a ROS 1 .bag file"
_BAG_MAGIC = b"#ROSBAG V2.0\n"


@dataclass
class _Part:
    """One topic's messages in one file, serialised, with what decoding them needs."""

    msgtype: str
    encoding: str
    definition: str = ""
    definition_encoding: str = "ros2msg"
    schema: Schema | None = None  # an MCAP ros2msg schema: decoded by mcap-ros2-support
    log_time: list[int] = field(default_factory=list)
    raw: list[bytes] = field(default_factory=list)
    count: int = 0


#: One file's topics: topic -> part.
_Parts = dict[str, _Part]


def open_bag(
    path: str | Path,
    *,
    topics: Iterable[str] | None = None,
    msg_paths: Sequence[str | Path] = (),
    on_truncated: OnTruncated | str = OnTruncated.salvage,
    stacklevel: int = 1,
) -> BagData:
    """Open a recording: an ``.mcap``, a rosbag2 directory, a ``.db3`` or a ROS 1 ``.bag``.

    Parameters
    ----------
    path : str or Path
        The file or rosbag2 directory.
    topics : iterable of str, optional
        The topics whose messages to load (``None``: all).  Every topic's type and count is listed
        either way; a topic asked for but absent is simply not in :attr:`BagData.topics`.  The
        decoders of these topics are built now, so an unknown type fails here, naming the topic.
    msg_paths : sequence of path
        ``data.msg_paths``: ``<pkg>/msg/<Type>.msg`` definitions for types the recording does not
        define (:mod:`pipeline.logs.typestore`).
    on_truncated : OnTruncated or its value, {"salvage", "refuse"}
        For a cut MCAP file (or split): keep the messages before the break with a warning, or raise.
    stacklevel : int
        Where a salvage warning points, counted from the caller of this function (1: its caller).

    Raises
    ------
    ValueError
        ``on_truncated`` is neither value.
    DataError
        A missing or unreadable path, an unknown form, a damaged file, an unknown message type.
    """
    on_truncated = as_mode(OnTruncated, on_truncated, "on_truncated")
    p = Path(path)
    want = None if topics is None else set(topics)
    paths = tuple(msg_paths)
    if not p.exists():
        raise DataError(f"{path}: no such file or directory; expected {FORMS}")
    _check_readable(p)
    if p.is_dir():
        return _open_rosbag2(p, want, paths, on_truncated, stacklevel + 1)
    suffix = p.suffix.lower()
    if suffix == ".mcap":
        parts, broken = _mcap_parts(p, want, on_truncated, stacklevel + 1)
        return _assemble(p, [p], "mcap", [parts], want, paths, broken=broken)
    if suffix == ".db3":
        return _assemble(p, [p], "db3", [_db3_parts(p, want)], want, paths)
    if suffix == ".bag":
        return _assemble(p, [p], "rosbag1", [_bag_parts(p, want)], want, paths)
    raise DataError(f"{path}: unknown kind of recording (suffix {p.suffix!r}); expected {FORMS}")


def _check_readable(p: Path) -> None:
    """Refuse a path this user may not read, naming it (rather than a PermissionError later)."""
    kind = "directory" if p.is_dir() else "file"
    try:
        list(p.iterdir()) if kind == "directory" else open(p, "rb").close()
    except PermissionError:
        raise DataError(f"{p}: permission denied: this user cannot read the {kind}") from None


def _add_part(f: Path, parts: _Parts, topic: str, part: _Part) -> _Part:
    """``parts[topic]``, set to ``part`` if new; a topic recorded with a second type is refused."""
    have = parts.setdefault(topic, part)
    if (have.msgtype, have.encoding) != (part.msgtype, part.encoding):
        raise DataError(
            f"{f}: topic {topic} is recorded as {have.msgtype} ({have.encoding}) and as {part.msgtype} "
            f"({part.encoding}); one topic must keep one type"
        )
    return have


# --------------------------------------------------------------------------------------------
# Assembling the files' parts into streams
# --------------------------------------------------------------------------------------------


def _assemble(
    p: Path,
    files: list[Path],
    fmt: str,
    per_file: list[_Parts],
    want: set[str] | None,
    msg_paths: tuple[str | Path, ...],
    *,
    broken: str | None = None,
    metadata: dict[str, Any] | None = None,
) -> BagData:
    """One :class:`TopicStream` per topic, its parts concatenated in file order."""
    bag = BagData(str(p), [str(f) for f in files], fmt, broken=broken, metadata=metadata or {})
    firsts: _Parts = {}
    for f, parts in zip(files, per_file):
        for topic, part in parts.items():
            _add_part(f, firsts, topic, part)
    for topic, first in firsts.items():
        pieces = [(f.name, parts[topic]) for f, parts in zip(files, per_file) if topic in parts]
        bag.counts[topic] = sum(part.count for _, part in pieces)
        raw = [r for _, part in pieces for r in part.raw]
        try:
            log_time = np.array([t for _, part in pieces for t in part.log_time], np.int64)
        except OverflowError:  # MCAP's log times are uint64
            raise DataError(f"{p}: topic {topic}: a log time past the year 2262: a damaged file") from None
        make = functools.partial(_make_decoder, p, topic, first, msg_paths)
        decoder = make() if want is None or topic in want else None
        # The split each message came from, for a decode error to name (one file: no need).
        split = [name for name, part in pieces for _ in part.raw] if len(files) > 1 else []
        bag.topics[topic] = TopicStream(
            topic=topic,
            msgtype=first.msgtype,
            encoding=first.encoding,
            log_time=log_time,
            raw=raw,
            decode=_locating(decoder or make, raw, log_time, f"{p}: topic {topic}: ", split),
            definition=decoder.definition if decoder else first.definition,
        )
    return bag


def _make_decoder(p: Path, topic: str, part: _Part, msg_paths: tuple[str | Path, ...]) -> Decoder:
    """The decoder of one topic: mcap-ros2-support for an MCAP ros2msg schema, else the typestore."""
    if part.schema is not None:
        tm = TopicMessages(topic, part.schema.name, part.schema.encoding, part.encoding, [], part.schema)
        return Decoder(ros2_decoder(str(p), tm), part.definition, "the recording")
    return decoder_for(
        part.msgtype,
        part.encoding,
        part.definition,
        msg_paths,
        definition_encoding=part.definition_encoding,
        path=str(p),
        topic=topic,
    )


def _locating(
    decoder: Decoder | Callable[[], Decoder], raw: list[bytes], log_time: np.ndarray, prefix: str, split: list
) -> Callable[[bytes], Any]:
    """``decode`` naming the message's index, log time (and split file) when it fails.

    The index is looked up only on failure (by identity, then equality), so the hot path costs one
    call; ``decoder`` may be a function building it on first use (the topics not loaded now).
    """
    built: list[Decoder] = [decoder] if isinstance(decoder, Decoder) else []

    def decode(data: bytes) -> Any:
        if not built:
            built.append(decoder())  # type: ignore[operator]
        try:
            return built[0].decode(data)
        except DataError as exc:
            i = next((k for k, r in enumerate(raw) if r is data), None)
            i = next((k for k, r in enumerate(raw) if r == data), None) if i is None else i
            if i is None:
                raise
            sec, ns = divmod(int(log_time[i]), 1_000_000_000)  # exact: a float would lose the ns
            at = f"message #{i}{f' in {split[i]}' if split else ''} (log time {sec}.{ns:09d} s): "
            msg = str(exc)
            msg = prefix + at + msg.removeprefix(prefix) if msg.startswith(prefix) else f"{msg} [{at}]"
            raise DataError(msg) from None

    return decode


# --------------------------------------------------------------------------------------------
# MCAP
# --------------------------------------------------------------------------------------------


def _mcap_parts(
    f: Path, want: set[str] | None, on_truncated: OnTruncated, stacklevel: int
) -> tuple[_Parts, str | None]:
    """The topics of one MCAP file, and why its scan stopped early (``None``: whole)."""
    scan = scan_file(str(f), on_truncated, stacklevel=stacklevel + 1)
    by_topic: dict[str, list[int]] = {}
    for cid in sorted(scan.channels):
        by_topic.setdefault(scan.channels[cid].topic, []).append(cid)
    parts: _Parts = {}
    for topic, cids in by_topic.items():
        for c in cids:
            chan = scan.channels[c]
            part = _add_part(
                f, parts, topic, _mcap_part(chan.message_encoding, scan.schemas.get(chan.schema_id))
            )
        lists = [scan.messages.get(c, []) for c in cids]
        part.count = sum(map(len, lists))
        if want is None or topic in want:
            msgs = lists[0] if len(lists) == 1 else list(heapq.merge(*lists, key=lambda m: m.log_time))
            part.log_time = [m.log_time for m in msgs]
            part.raw = [m.data for m in msgs]
    return parts, scan.broken


def _mcap_part(encoding: str, schema: Schema | None) -> _Part:
    """A topic's type and decoding facts from its MCAP channel and schema."""
    name = schema.name if schema else ""
    data = schema.data.decode("utf-8", errors="replace") if schema else ""
    fmt = schema.encoding if schema else ""
    if encoding == "json":
        return _Part(name, "json", data, fmt)
    if encoding == "cdr" and fmt == "ros2msg" and data.strip():
        return _Part(normalise_msgtype(name), "cdr", data, fmt, schema=schema)
    if encoding in ("cdr", "ros1"):
        return _Part(normalise_msgtype(name), encoding, data, "ros2idl" if fmt == "ros2idl" else "msg")
    # Left to the decoder to refuse, so that an unused protobuf topic does not fail the file.
    return _Part(name, encoding, data, fmt)


# --------------------------------------------------------------------------------------------
# rosbag2 directories
# --------------------------------------------------------------------------------------------


def _metadata(p: Path) -> dict[str, Any]:
    """``rosbag2_bagfile_information`` of ``p/metadata.yaml``, or the directory refused."""
    meta = p / "metadata.yaml"
    if not meta.is_file():
        inside = sorted(f.name for f in p.iterdir() if f.suffix in (".mcap", ".db3"))
        if inside:
            raise DataError(
                f"{p}: not a rosbag2 directory: no metadata.yaml, so the order of its split files "
                f"({', '.join(inside)}) is unknown; open one file (e.g. {p / inside[0]}) or recreate "
                f"metadata.yaml with `ros2 bag reindex {p}`"
            )
        raise DataError(f"{p}: not a rosbag2 directory: no metadata.yaml; expected {FORMS}")
    _check_readable(meta)
    try:
        doc = yaml.safe_load(meta.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise DataError(f"{meta}: not valid YAML ({exc}); expected rosbag2's metadata.yaml") from None
    info = doc.get("rosbag2_bagfile_information") if isinstance(doc, dict) else None
    if not isinstance(info, dict) or not isinstance(info.get("relative_file_paths"), list):
        raise DataError(
            f"{meta}: not rosbag2 metadata: expected a 'rosbag2_bagfile_information' mapping with "
            "'storage_identifier' and 'relative_file_paths'"
        )
    storage = info.get("storage_identifier")
    if storage not in ("mcap", "sqlite3"):
        raise DataError(f"{meta}: unknown storage_identifier {storage!r}; expected 'mcap' or 'sqlite3'")
    if str(info.get("compression_mode") or "").lower() == "file":
        raise DataError(
            f"{p}: split files compressed whole ({info.get('compression_format')}); decompress them "
            "first (`ros2 bag convert` to an uncompressed bag)"
        )
    return info


def _open_rosbag2(
    p: Path,
    want: set[str] | None,
    msg_paths: tuple[str | Path, ...],
    on_truncated: OnTruncated,
    stacklevel: int,
) -> BagData:
    info = _metadata(p)
    storage = info["storage_identifier"]
    # Only the file names count, as in rosbag2 (old versions stored paths relative to elsewhere).
    files = [p / PurePath(str(r)).name for r in info["relative_file_paths"]]
    for f in files:
        if not f.is_file():
            raise DataError(f"{p}/metadata.yaml lists split file {f.name}, which is missing from {p}")
        _check_readable(f)
    per_file: list[_Parts] = []
    broken = None
    for k, f in enumerate(files):
        if storage == "mcap":
            parts, broken = _mcap_parts(f, want, on_truncated, stacklevel + 1)
        else:
            parts = _db3_parts(f, want)
        if str(info.get("compression_mode") or "").lower() == "message":
            _decompress(f, parts)
        per_file.append(parts)
        if broken is not None and k + 1 < len(files):
            broken += f"; the later split files ({', '.join(x.name for x in files[k + 1 :])}) were not read"
            warnings.warn(f"{p}: {broken}", stacklevel=stacklevel + 1)
            files = files[: k + 1]
            break
    keys = ("version", "storage_identifier", "ros_distro", "compression_mode", "compression_format")
    meta = {k: info[k] for k in keys if k in info}
    return _assemble(p, files, f"rosbag2-{storage}", per_file, want, msg_paths, broken=broken, metadata=meta)


def _decompress(f: Path, parts: _Parts) -> None:
    """Undo rosbag2's per-message zstd compression (``compression_mode: message``) in place."""
    dec = zstandard.ZstdDecompressor()
    for topic, part in parts.items():
        for i, r in enumerate(part.raw):
            try:
                part.raw[i] = dec.decompressobj().decompress(r)
            except zstandard.ZstdError as exc:
                raise DataError(f"{f}: topic {topic}: message #{i} does not zstd-decompress: {exc}") from None


# --------------------------------------------------------------------------------------------
# sqlite3 (.db3)
# --------------------------------------------------------------------------------------------


def _db3_parts(f: Path, want: set[str] | None) -> _Parts:
    """The topics of one rosbag2 sqlite3 file, messages in message-id order."""
    if f.stat().st_size == 0:
        raise DataError(f"{f}: empty file (0 bytes); expected a rosbag2 .db3 (sqlite3) file")
    try:
        with closing(sqlite3.connect(f"{f.resolve().as_uri()}?mode=ro", uri=True)) as con:
            return _db3_read(f, con, want)
    except (sqlite3.Error, UnicodeDecodeError) as exc:  # a damaged text column fails to decode
        what = "not a database" if "not a database" in str(exc) else "a damaged sqlite3 database"
        raise DataError(
            f"{f}: {what} (sqlite3: {exc}); expected a rosbag2 .db3 file (for a damaged one, "
            f"`sqlite3 {f.name} .recover` may rescue rows)"
        ) from None


def _db3_read(f: Path, con: sqlite3.Connection, want: set[str] | None) -> _Parts:
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    if not {"topics", "messages"} <= tables:
        raise DataError(
            f"{f}: an sqlite3 database but not a rosbag2 bag: no 'topics' and 'messages' tables "
            f"(it has {sorted(tables)})"
        )
    defs: dict[str, tuple[str, str]] = {}
    if "message_definitions" in tables:  # Iron and later; Humble's bags have none
        query = "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions ORDER BY id"
        for name, enc, text in con.execute(query):
            defs.setdefault(str(name), (str(text), str(enc)))
    counts = dict(con.execute("SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id").fetchall())
    parts: _Parts = {}
    ids: dict[int, _Part] = {}
    query = "SELECT id, name, type, serialization_format FROM topics ORDER BY id"
    for tid, name, typ, fmt in con.execute(query):
        text, enc = defs.get(str(typ), ("", "ros2msg"))
        part = _add_part(f, parts, str(name), _Part(normalise_msgtype(str(typ)), str(fmt), text, enc))
        part.count += counts.get(tid, 0)
        if want is None or name in want:
            ids[tid] = part
    marks = ",".join("?" * len(ids))
    query = f"SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN ({marks}) ORDER BY id"
    for tid, stamp, data in con.execute(query, list(ids)):
        if not isinstance(data, bytes) or not isinstance(stamp, int):  # sqlite columns are untyped
            raise DataError(f"{f}: damaged database: a message of topic id {tid} lacks a blob or timestamp")
        ids[tid].log_time.append(stamp)
        ids[tid].raw.append(data)
    return parts


# --------------------------------------------------------------------------------------------
# ROS 1 (.bag)
# --------------------------------------------------------------------------------------------


def _check_bag_header(f: Path) -> None:
    """Refuse a file that is no ROS 1 bag, or an unindexed or cut one, saying which."""
    size = f.stat().st_size
    with open(f, "rb") as fh:
        head = fh.read(len(_BAG_MAGIC))
        if head != _BAG_MAGIC:
            raise DataError(f"{f}: not a ROS 1 bag (byte 0: {head!r}; expected the magic {_BAG_MAGIC!r})")
        try:
            index_pos = Header.read(fh, RecordType.BAGHEADER).get_uint64("index_pos")
        except Exception as exc:  # noqa: BLE001 - rosbags' ReaderError, or ValueError for a bad op
            raise DataError(
                f"{f}: corrupt ROS 1 bag: unreadable bag header at byte offset 13 ({exc})"
            ) from None
    if index_pos == 0:
        raise DataError(
            f"{f}: unindexed ROS 1 bag (the recorder did not close it); run `rosbag reindex {f.name}`"
        )
    if index_pos >= size:
        raise DataError(
            f"{f}: truncated ROS 1 bag: its index should start at byte offset {index_pos} but the file "
            f"ends at byte {size}; `rosbag reindex` may recover the chunks before the cut"
        )


def _bag_parts(f: Path, want: set[str] | None) -> _Parts:
    """The topics of a ROS 1 bag, messages in file order."""
    _check_bag_header(f)
    reader = Rosbag1Reader(f)
    try:
        reader.open()
    except Exception as exc:  # noqa: BLE001 - ReaderError, AssertionError, struct/lz4 errors on damage
        raise DataError(f"{f}: corrupt ROS 1 bag: {exc or type(exc).__name__}") from None
    try:
        parts: _Parts = {}
        conns: dict[str, list[int]] = {}
        for c in reader.connections:
            new = _Part(normalise_msgtype(c.msgtype), "ros1", c.msgdef.data, "msg")
            _add_part(f, parts, c.topic, new).count += len(reader.indexes.get(c.id, []))
            conns.setdefault(c.topic, []).append(c.id)
        for topic, ids in conns.items():
            if want is None or topic in want:
                _bag_messages(f, reader, parts[topic], ids)
        return parts
    finally:
        reader.close()


def _bag_messages(f: Path, reader: Rosbag1Reader, part: _Part, ids: list[int]) -> None:
    """Read the messages of connections ``ids`` in file order (chunk position, then offset)."""
    entries = sorted((e.chunk_pos, e.offset, e.time) for c in ids for e in reader.indexes.get(c, []))
    current, chunk = -1, BytesIO()
    assert reader.bio is not None
    for pos, offset, time in entries:
        try:
            if pos != current:
                info = reader.chunks[pos]
                reader.bio.seek(info.datapos)
                chunk, current = BytesIO(info.decompressor(read_bytes(reader.bio, info.datasize))), pos
            chunk.seek(offset)
            while (header := Header.read(chunk)).get_uint8("op") == RecordType.CONNECTION:
                chunk.seek(read_uint32(chunk), os.SEEK_CUR)
            if header.get_uint8("op") != RecordType.MSGDATA:
                raise ValueError("the index points at no message record")
            data = read_bytes(chunk, read_uint32(chunk))
        except Exception as exc:  # noqa: BLE001 - a damaged chunk: bad compression, header, length
            raise DataError(
                f"{f}: corrupt ROS 1 bag: the chunk at byte offset {pos} (message at offset {offset} in it, "
                f"log time {time * 1e-9:.9f} s): {exc or type(exc).__name__}"
            ) from None
        part.log_time.append(time)
        part.raw.append(data)
