"""Read an MCAP file in one linear, CRC-validated pass, and locate where a bad file breaks.

Why a pass of our own instead of mcap's indexed reader: a log from a device that crashed, a copy
cut short or a flipped bit must be reported with the byte offset where it breaks, and a truncated
file should still give the messages before the break.  So every record is read in file order
with chunk CRCs and the data-section CRC checked, and a failure is classified:

* **unfinished** -- the file ends cleanly after a record but has no footer (recorder stopped);
* **truncated** -- the file ends inside a record;
* **corrupted** -- a record is whole but wrong (CRC mismatch, undecompressable chunk, ...).

The first two are *breaks*: :func:`scan_file` salvages the messages before them (with a warning)
or refuses the file, as the caller asks; corruption always raises :class:`DataError`.  The result,
:class:`Scan`, keeps the raw schemas, channels and messages; :func:`topic_messages` gathers one
topic's messages for the codecs.
"""

from __future__ import annotations

import enum
import io
import struct
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.records import Channel, Chunk, DataEnd, Footer, Message, Schema
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk

from pipeline.logs.modes import OnTruncated
from pipeline.runtime.errors import DataError

__all__ = [
    "BreakKind",
    "Scan",
    "TopicMessages",
    "classify_break",
    "read_file",
    "scan_bytes",
    "scan_file",
    "topic_messages",
    "topics_found",
]

_MAGIC = b"\x89MCAP0\r\n"
# A Footer record: opcode 0x02, length 20 (summary start, summary offset start, summary CRC).
_FOOTER_OPCODE = 0x02
_FOOTER_RECORD = 1 + 8 + 20


@dataclass
class Scan:
    """The records of one file, as far as it could be read.

    Attributes
    ----------
    schemas, channels : dict
        By id.
    messages : dict
        Channel id -> its messages, in file order.
    broken : str or None
        Why the pass stopped early (truncated / unfinished), a complete message naming the file
        and byte offset; ``None`` for a whole file.
    n_messages : int
        Messages kept (the number a salvage reports).
    """

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: dict[int, list[Message]] = field(default_factory=dict)
    broken: str | None = None
    n_messages: int = 0

    def keep(self, rec: Any) -> None:
        """Store a schema, channel or message record; others (statistics, indexes) are not needed."""
        if isinstance(rec, Message):
            self.messages.setdefault(rec.channel_id, []).append(rec)
            self.n_messages += 1
        elif isinstance(rec, Channel):
            self.channels[rec.id] = rec
        elif isinstance(rec, Schema):
            self.schemas[rec.id] = rec


@dataclass
class TopicMessages:
    """One topic's messages with what a codec needs to decode them (schema and encodings)."""

    topic: str
    schema_name: str
    schema_encoding: str
    message_encoding: str
    messages: list[Message]
    schema: Schema | None


def read_file(path: str) -> bytes:
    """The bytes of ``path``, with a :class:`DataError` a user understands for a wrong path."""
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise DataError(f"{path}: no such file; expected an MCAP log") from None
    except IsADirectoryError:
        raise DataError(f"{path}: is a directory; expected an MCAP log file") from None
    except PermissionError:
        raise DataError(f"{path}: permission denied: the file cannot be read by this user") from None


def scan_file(path: str, on_truncated: OnTruncated, *, stacklevel: int = 1) -> Scan:
    """Read and scan ``path``, then salvage or refuse a truncated/unfinished file.

    Parameters
    ----------
    path : str
        The file.
    on_truncated : OnTruncated
        ``salvage`` keeps the messages before a break and warns how many; ``refuse`` raises.
    stacklevel : int
        Where the salvage warning points, counted from the caller of this function (1: the line
        calling it; 2: its caller), so that :func:`pipeline.logs.reader.read_log` can attribute
        the warning to *its* caller, the code that named the file.

    Raises
    ------
    DataError
        See :func:`read_file` and :func:`scan_bytes`; a break with ``on_truncated="refuse"``.
    """
    scan = scan_bytes(path, read_file(path))
    if scan.broken is not None:
        if not scan.channels:
            # Nothing of the recording survives the break: say so, rather than let the reader
            # report the pose topic missing from a file that was merely cut in its header.
            raise DataError(f"{scan.broken}; no channel or message lies before the break, nothing to salvage")
        if on_truncated is OnTruncated.refuse:
            raise DataError(f"{scan.broken} (on_truncated={OnTruncated.refuse.value!r})")
        warnings.warn(
            f"{scan.broken}; salvaged the {scan.n_messages} messages before the break",
            stacklevel=stacklevel + 1,
        )
    return scan


def _check_magic(path: str, raw: bytes) -> None:
    if len(raw) == 0:
        raise DataError(f"{path}: empty file (0 bytes); expected an MCAP log")
    if len(raw) < 8 or raw[:8] != _MAGIC:
        raise DataError(
            f"{path}: not an MCAP file (byte 0: {raw[:8]!r}; expected the magic b'\\x89MCAP0\\r\\n')"
        )


class BreakKind(enum.StrEnum):
    """How a file that cannot be read to its end breaks (see the module doc)."""

    unfinished = "unfinished"  # ends cleanly after a record, without a footer: a break
    truncated = "truncated"  # ends inside a record: a break
    corrupted = "corrupted"  # a whole record that is wrong: never salvaged


def classify_break(path: str, raw: bytes, offset: int, exc: BaseException) -> tuple[BreakKind, str]:
    """``(kind, description)`` of a failure to read the record starting at ``offset``.

    The reader's exception alone does not say whether the file was cut or damaged; the record
    header does: a declared length running past the end of the file is a truncation.
    """
    size = len(raw)
    offset = max(offset, len(_MAGIC))  # the first read takes the magic with the Header record
    if offset >= size:
        return BreakKind.unfinished, (
            f"{path}: unfinished MCAP file: no footer (the file ends cleanly at byte {size} after "
            "the last record; was the recorder stopped?)"
        )
    if offset + 9 > size:
        return BreakKind.truncated, (
            f"{path}: truncated MCAP file: it ends at byte {size} inside a record header starting "
            f"at byte offset {offset}"
        )
    opcode = raw[offset]
    (length,) = struct.unpack_from("<Q", raw, offset + 1)
    if offset + 9 + length > size and _ends_whole(raw):
        # The file still ends with its footer and closing magic, so it was not cut short: the
        # length itself is damaged, and salvaging would silently drop the rest of a whole file.
        return BreakKind.corrupted, (
            f"{path}: corrupted MCAP record at byte offset {offset} (opcode 0x{opcode:02x}): it declares "
            f"{length} bytes, past the end of the file at byte {size}, yet the file ends with a whole "
            "footer; a damaged length, not a truncation"
        )
    if offset + 9 + length > size:
        return BreakKind.truncated, (
            f"{path}: truncated MCAP file: the record at byte offset {offset} (opcode 0x{opcode:02x}) "
            f"declares {length} bytes but the file ends at byte {size}"
        )
    return BreakKind.corrupted, (
        f"{path}: corrupted MCAP record at byte offset {offset} (opcode 0x{opcode:02x}): {exc}"
    )


def _runs_past_end(raw: bytes, offset: int) -> bool:
    """Whether the record starting at ``offset`` declares more bytes than the file has."""
    if offset < len(_MAGIC):
        return False
    (length,) = struct.unpack_from("<Q", raw, offset + 1)
    return offset + 9 + length > len(raw)


def _ends_whole(raw: bytes) -> bool:
    """Whether ``raw`` ends with a Footer record and the closing magic, as a finished file does."""
    footer = len(raw) - len(_MAGIC) - _FOOTER_RECORD
    return (
        footer >= len(_MAGIC)
        and raw[-len(_MAGIC) :] == _MAGIC
        and raw[footer] == _FOOTER_OPCODE
        and struct.unpack_from("<Q", raw, footer + 1)[0] == _FOOTER_RECORD - 9
    )


def _keep_chunk(path: str, scan: Scan, chunk: Chunk, offset: int) -> None:
    """Decompress a chunk (CRC checked) into ``scan``; any failure is corruption at ``offset``."""
    try:
        inner = breakup_chunk(chunk, validate_crc=True)
    except CRCValidationError as exc:
        raise DataError(f"{path}: corrupted chunk at byte offset {offset}: CRC mismatch ({exc})") from None
    except Exception as exc:  # noqa: BLE001 - e.g. zstd refusing a damaged frame
        raise DataError(
            f"{path}: corrupted chunk at byte offset {offset}: cannot decompress or parse its records ({exc})"
        ) from None
    for r in inner:
        scan.keep(r)


def scan_bytes(path: str, raw: bytes) -> Scan:
    """Every schema, channel and message of ``raw``, up to the first break.

    Raises
    ------
    DataError
        Empty, not MCAP, or corrupted (chunk CRC, data-section CRC, undecompressable chunk,
        malformed record), with the byte offset.  A break is *not* raised: it is recorded in
        :attr:`Scan.broken` for :func:`scan_file` to judge.
    """
    _check_magic(path, raw)
    scan = Scan()
    stream = io.BytesIO(raw)
    records = StreamReader(stream, emit_chunks=True, validate_crcs=True).records
    while True:
        offset = stream.tell()
        try:
            rec = next(records)
        except StopIteration:
            break
        except CRCValidationError as exc:
            raise DataError(
                f"{path}: corrupted MCAP file: data-section CRC mismatch "
                f"(DataEnd at byte offset {offset}): {exc}"
            ) from None
        except Exception as exc:  # noqa: BLE001 - every reader failure becomes a located DataError
            kind, what = classify_break(path, raw, offset, exc)
            if kind is BreakKind.corrupted:
                raise DataError(what) from None
            scan.broken = what
            break
        if _runs_past_end(raw, offset):
            # The reader hands back a short read as a record; the declared length says it is not whole.
            kind, what = classify_break(path, raw, offset, EOFError("record runs past the end of the file"))
            if kind is BreakKind.corrupted:
                raise DataError(what) from None
            scan.broken = what
            break
        if isinstance(rec, Chunk):
            _keep_chunk(path, scan, rec, offset)
        elif not isinstance(rec, (Footer, DataEnd)):
            scan.keep(rec)
    return scan


def topics_found(scan: Scan) -> dict[str, str]:
    """Every topic of the scan -> its schema name (``""`` when schemaless), in channel-id order."""
    return {
        c.topic: (scan.schemas[c.schema_id].name if c.schema_id in scan.schemas else "")
        for c in sorted(scan.channels.values(), key=lambda c: c.id)
    }


def topic_messages(scan: Scan, topic: str) -> TopicMessages | None:
    """The messages of ``topic`` over all its channels, in log-time order; ``None`` if absent.

    The schema and encodings are those of the topic's first channel.
    """
    chans = [c for c in scan.channels.values() if c.topic == topic]
    if not chans:
        return None
    msgs: list[Message] = []
    for c in chans:
        msgs.extend(scan.messages.get(c.id, []))
    # Sort by log time (stable) ourselves: a salvaged or unindexed file comes in file order.
    msgs.sort(key=lambda m: m.log_time)
    c = chans[0]
    schema = scan.schemas.get(c.schema_id)
    return TopicMessages(
        topic=topic,
        schema_name=schema.name if schema else "",
        schema_encoding=schema.encoding if schema else "",
        message_encoding=c.message_encoding,
        messages=msgs,
        schema=schema,
    )
