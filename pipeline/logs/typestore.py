"""The message definitions a recording is decoded with, and a decoder for each (type, encoding).

Where a definition comes from, in this order (the first that knows a type wins, type by type, so a
recording's definition of its own type may still lean on standard types it does not spell out):

1. the recording itself: an MCAP schema, a ROS 1 connection's ``message_definition``, the
   ``message_definitions`` table of a rosbag2 ``.db3`` written by Iron or later;
2. the user's ``data.msg_paths``: directories searched recursively for ``<pkg>/msg/<Type>.msg``, or
   single ``.msg`` files (their package is the directory above ``msg``);
3. the definitions shipped in ``pipeline/logs/msgdefs`` of the common haptic drivers' own types
   (``omni_msgs``, ``phantom_omni``, ``geomagic_control``; sources in its README);
4. the standard types of rosbags' typestores: ``Stores.ROS2_HUMBLE`` for CDR (ROS 2),
   ``Stores.ROS1_NOETIC`` for a ROS 1 bag (a ROS 2 store mis-reads ROS 1 headers, which have ``seq``).

The user's files come before the shipped ones on purpose: the driver forks disagree (one
``omni_msgs/OmniState`` has an extra field), and a user who names a definition means that one.

Why this matters: a Humble ``.db3`` holds no definitions at all, so its custom types can only be
decoded from ``.msg`` text.  A type found nowhere raises :class:`DataError` naming the type, the
topic, the file, and how to supply it (``data.msg_paths=[path/to/<pkg>/msg]``).

Decoding goes through rosbags' generated (de)serialisers (``deserialize_cdr``/``deserialize_ros1``)
on a store holding exactly the resolved types; JSON through ``json.loads`` into attribute objects.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from pipeline.logs.stream import normalise_msgtype
from pipeline.runtime.errors import DataError

__all__ = [
    "HOW_TO_SUPPLY",
    "MSGDEFS_DIR",
    "STANDARD_STORES",
    "Decoder",
    "decoder_for",
    "json_decode",
    "msg_files",
    "resolve_types",
    "shipped_msg_files",
]

#: The shipped ``<pkg>/msg/<Type>.msg`` files of the haptic drivers.
MSGDEFS_DIR = Path(__file__).with_name("msgdefs")
#: The rosbags store of the standard types, per serialisation.
STANDARD_STORES = {"cdr": Stores.ROS2_HUMBLE, "ros1": Stores.ROS1_NOETIC}
#: What an error about a missing definition tells the user to do.
HOW_TO_SUPPLY = "data.msg_paths=[path/to/<pkg>/msg]"

_SEP = "=" * 80
#: Types whose definitions are kept in a typestore at most this many (a run reads few distinct ones).
_CACHE_SIZE = 256

#: A parsed definition, as rosbags keeps it: type -> (constants, fields).
Typesdict = dict[str, tuple[list, list]]


@dataclass(frozen=True)
class Decoder:
    """How one topic's messages are decoded.

    Attributes
    ----------
    decode : callable
        ``decode(raw)`` -> the message with attribute access; raises :class:`DataError` naming the
        file, topic and type.
    definition : str
        The definition text used: the recording's own, else one generated from the resolved types.
    origin : str
        Where the definition of the topic's type came from (for error messages and ``inspect``).
    """

    decode: Callable[[bytes], Any]
    definition: str
    origin: str


def _where(path: str, topic: str) -> str:
    return f"{path}: topic {topic}" if topic else path


# --------------------------------------------------------------------------------------------
# The sources of definitions
# --------------------------------------------------------------------------------------------


def msg_files(paths: Sequence[str | Path]) -> dict[str, Path]:
    """``pkg/msg/Type`` -> its ``.msg`` file, over the ``data.msg_paths`` entries (first one wins).

    Raises
    ------
    DataError
        An entry that does not exist, or a file that is not ``<pkg>/msg/<Type>.msg``.
    """
    found: dict[str, Path] = {}
    for p in map(Path, paths):
        if p.is_file():
            if p.suffix != ".msg" or p.parent.name != "msg":
                raise DataError(
                    f"{p}: data.msg_paths names a file that is not <pkg>/msg/<Type>.msg (the package "
                    "is the name of the directory above 'msg')"
                )
            files = [p]
        elif p.is_dir():
            # Only files in a 'msg' directory are messages (srv/ and action/ hold other things).
            files = sorted(f for f in p.rglob("*.msg") if f.parent.name == "msg")
        else:
            raise DataError(
                f"{p}: data.msg_paths entry does not exist; expected a directory holding "
                "<pkg>/msg/<Type>.msg files, or one such file"
            )
        for f in files:
            found.setdefault(f"{f.parent.parent.name}/msg/{f.stem}", f)
    return found


@lru_cache(maxsize=1)
def shipped_msg_files() -> dict[str, Path]:
    """``pkg/msg/Type`` -> shipped ``.msg`` file (:data:`MSGDEFS_DIR`)."""
    return msg_files([MSGDEFS_DIR])


@cache
def _standard(family: str) -> Typestore:
    return get_typestore(STANDARD_STORES[family])


@lru_cache(maxsize=_CACHE_SIZE)
def _parse_file(path: Path, name: str, mtime_ns: int) -> Typesdict:
    """The definition of ``name`` in the ``.msg`` file ``path`` (``mtime_ns`` keys the cache)."""
    try:
        return get_types_from_msg(path.read_text(encoding="utf-8"), name)
    except Exception as exc:  # noqa: BLE001 - rosbags' parser raises several types
        raise DataError(f"{path}: cannot parse the definition of {name}: {exc}") from None


def _parse_definition(text: str, msgtype: str, fmt: str, where: str) -> Typesdict:
    """The types of a recording's definition text (``ros2msg``/``msg`` or ``ros2idl``)."""
    if not text.strip():
        return {}
    try:
        if fmt == "ros2idl":
            sections = text.split(f"{_SEP}\nIDL: ")
            out: Typesdict = {}
            for section in sections if len(sections) > 1 else ["\n" + text]:
                if section.strip():
                    out.update(get_types_from_idl(section.split("\n", 1)[1]))
            return out
        return get_types_from_msg(text, msgtype)
    except Exception as exc:  # noqa: BLE001
        raise DataError(
            f"{where}: cannot parse the recording's {fmt} definition of {msgtype}: {exc}"
        ) from None


def _dependencies(fields: list) -> Iterator[str]:
    """The message types the fields of one type refer to."""
    for _, desc in fields:
        node, arg = desc
        if node in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            node, arg = arg[0]
        if node == Nodetype.NAME:
            yield arg


def resolve_types(
    msgtype: str,
    family: str,
    recorded: Typesdict,
    msg_paths: Sequence[str | Path] = (),
    *,
    where: str = "",
) -> tuple[Typesdict, str]:
    """Every type ``msgtype`` needs, each from the first source that knows it (module doc).

    Parameters
    ----------
    msgtype : str
        ``pkg/msg/Name``.
    family : {"cdr", "ros1"}
        Selects the standard store.
    recorded : dict
        The types of the recording's own definition (may be empty).
    msg_paths : sequence of path
        The user's ``data.msg_paths``.
    where : str
        ``file: topic ...`` for error messages.

    Returns
    -------
    types, origin
        The types to register, and where ``msgtype``'s own definition came from.

    Raises
    ------
    DataError
        A type found in no source (naming it, what needs it, and how to supply it).
    """
    standard = _standard(family).fielddefs
    user: dict[str, Path] | None = None  # scanned only if the recording lacks a type
    out: Typesdict = {}
    origin = ""
    stack = [(msgtype, "")]
    while stack:
        name, parent = stack.pop()
        if name in out:
            continue
        if name in recorded:
            out[name], src = recorded[name], "the recording"
        else:
            user = msg_files(msg_paths) if user is None else user
            shipped = shipped_msg_files()
            if name in user:
                f = user[name]
                out[name], src = _parse_file(f, name, f.stat().st_mtime_ns)[name], f"data.msg_paths ({f})"
            elif name in shipped:
                f = shipped[name]
                out[name], src = _parse_file(f, name, f.stat().st_mtime_ns)[name], f"the shipped {f}"
            elif name in standard:
                out[name], src = standard[name], f"rosbags' {STANDARD_STORES[family].name} types"
            else:
                pkg = name.split("/")[0]
                needed = f" (needed by {parent})" if parent else ""
                raise DataError(
                    f"{where}: unknown message type {name}{needed}: the recording carries no definition "
                    f"of it and none is in data.msg_paths {list(map(str, msg_paths))}, the shipped driver "
                    f"definitions or the standard types; give its .msg file: "
                    f"data.msg_paths=[path/to/{pkg}/msg]"
                )
        if name == msgtype:
            origin = src
        stack.extend((d, name) for d in _dependencies(out[name][1]))
    return out, origin


# --------------------------------------------------------------------------------------------
# Decoders
# --------------------------------------------------------------------------------------------


def json_decode(raw: bytes) -> Any:
    """A JSON message as attribute objects (``msg.stamp.sec``); ``json.loads`` errors propagate."""
    return json.loads(raw, object_hook=lambda d: SimpleNamespace(**d))


#: Built stores by (type, family, definition, format, msg_paths); see :func:`_store`.
_STORES: dict[tuple[str, str, str, str, tuple[str, ...]], tuple[Typestore, str, str]] = {}


def _store(
    msgtype: str, family: str, definition: str, fmt: str, msg_paths: tuple[str, ...], where: str
) -> tuple[Typestore, str, str]:
    """A store holding ``msgtype`` and its dependencies, its origin and its definition text.

    Cached (building runs rosbags' code generator) unless a type came from ``msg_paths``, whose
    files the user may be editing; ``where`` only words errors, which are never cached.
    """
    key = (msgtype, family, definition, fmt, msg_paths)
    if key in _STORES:
        return _STORES[key]
    recorded = _parse_definition(definition, msgtype, fmt, where)
    types, origin = resolve_types(msgtype, family, recorded, msg_paths, where=where)
    store = get_typestore(Stores.EMPTY)
    try:
        store.register(types)
        text = definition or store.generate_msgdef(msgtype, ros_version=1 if family == "ros1" else 2)[0]
    except Exception as exc:  # noqa: BLE001 - a conflicting or unusable definition
        raise DataError(f"{where}: cannot use the definition of {msgtype} ({origin}): {exc}") from None
    if not (msg_paths and msg_files(msg_paths).keys() & types.keys()):
        if len(_STORES) >= _CACHE_SIZE:
            _STORES.clear()
        _STORES[key] = (store, origin, text)
    return store, origin, text


def decoder_for(
    msgtype: str,
    encoding: str,
    definition: str | None = None,
    msg_paths: Sequence[str | Path] = (),
    *,
    definition_encoding: str = "ros2msg",
    path: str = "",
    topic: str = "",
) -> Decoder:
    """The decoder of ``msgtype`` messages serialised as ``encoding``.

    Parameters
    ----------
    msgtype : str
        The type, ``pkg/msg/Name`` or ``pkg/Name`` (normalised); for JSON, any schema name.
    encoding : {"cdr", "ros1", "json"}
        The serialisation.
    definition : str, optional
        The recording's own definition text (``None`` or empty: it has none).
    msg_paths : sequence of path
        The user's ``data.msg_paths``.
    definition_encoding : {"ros2msg", "ros2idl", "msg"}
        The format of ``definition``.
    path, topic : str
        The file and topic, for error messages.

    Raises
    ------
    DataError
        An unknown encoding, a type found nowhere, an unusable definition; and from ``decode``, a
        message that does not decode.
    """
    where = _where(path, topic)
    if encoding == "json":

        def decode_json(raw: bytes) -> Any:
            try:
                return json_decode(raw)
            except ValueError as exc:
                raise DataError(f"{where}: message is not JSON ({msgtype}): {exc}") from None

        return Decoder(decode_json, definition or "", "JSON")
    if encoding not in STANDARD_STORES:
        raise DataError(
            f"{where}: unknown message encoding {encoding!r} (type {msgtype}); expected 'cdr' (ROS 2), "
            "'ros1' (a ROS 1 bag) or 'json'"
        )
    msgtype = normalise_msgtype(msgtype)
    paths = tuple(map(str, msg_paths))
    store, origin, text = _store(msgtype, encoding, definition or "", definition_encoding, paths, where)
    deserialize = store.deserialize_ros1 if encoding == "ros1" else store.deserialize_cdr
    hint = "" if origin == "the recording" else f"; if the recorder's differs, {HOW_TO_SUPPLY}"

    def decode(raw: bytes) -> Any:
        try:
            return deserialize(raw, msgtype)
        except Exception as exc:  # noqa: BLE001 - rosbags' serde raises several types on bad bytes
            raise DataError(
                f"{where}: cannot decode {msgtype} message ({len(raw)} bytes) with the definition "
                f"from {origin}: {exc}{hint}"
            ) from None

    return Decoder(decode, text, origin)
