"""Write one recording into every format a lab records, with each format's own writer.

Not a conftest: plain functions other tests import (``from tests.bag_fixtures import ...``).

* :func:`write_recording` -- the general writer: a list of :class:`Series` (topic, type, messages as
  nested dicts with their log times) into one of :data:`FORMATS`.  The messages go into the file in
  one order, the same for every format (the series merged by log time, each keeping its own order),
  so that readers can be held to "same file order".  Custom types are given as ``.msg`` text
  (``custom={"lab_msgs/msg/X": "..."}``) and registered in the writing typestore; fields a message
  dict leaves out take their zero value.
* :class:`Session` / :func:`make_session` / :func:`session_series` -- one haptic session (pose stamps,
  log times that may differ from them by a driver-clock offset, positions, orientations, button
  events, optional wrench and joints) as series; :func:`write_session_log` writes it with the
  project's own :func:`pipeline.logs.writer.write_log` instead.

Formats and writers:

========================  ===================================================================
``mcap``                  mcap-ros2-support's ``mcap_ros2.writer.Writer`` (zstd chunks, CRCs)
``rosbag2-mcap``          ``rosbags.rosbag2.Writer`` (version 9, mcap storage; uncompressed, no CRCs)
``rosbag2-sqlite3``       ``rosbags.rosbag2.Writer`` (version 9, sqlite3 storage, with definitions)
``db3``                   the ``.db3`` of ``rosbag2-sqlite3`` alone, no ``metadata.yaml``
``humble-rosbag2``        ``rosbag2-sqlite3`` rewritten to what Humble records (below)
``humble-db3``            the ``.db3`` of ``humble-rosbag2`` alone
``rosbag1``               ``rosbags.rosbag1.Writer`` (ROS 1 types from ``Stores.ROS1_NOETIC``)
========================  ===================================================================

Humble: rosbags writes only rosbag2 versions 8 and 9, and always a ``message_definitions`` table, so
the Humble form is made by rewriting its output the way Humble (rosbag2 0.15.4+) lays it out: sqlite
schema version 3 (``schema`` table, ``ros_distro`` ``humble``), ``topics`` without
``type_description_hash``, no ``message_definitions`` nor ``metadata`` tables (``VACUUM`` so no text
of a definition survives in free pages), and ``metadata.yaml`` version 5 without type hashes.
``splits=k`` writes ``k`` bags with rosbags (whose writer cannot split) and joins their files into one
directory, ``<name>_0.<ext>`` ..., under one ``metadata.yaml`` listing them in order.
"""

from __future__ import annotations

import heapq
import shutil
import sqlite3
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from mcap_ros2.writer import Writer as McapRos2Writer
from rosbags.interfaces import Nodetype
from rosbags.rosbag1 import Writer as Rosbag1Writer
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from pipeline.logs.haptic_log import HapticLog, Topics
from pipeline.logs.typestore import shipped_msg_files
from pipeline.logs.writer import write_log

__all__ = [
    "DIRECTORY_FORMATS",
    "FORMATS",
    "OMNI_BUTTON",
    "T0",
    "Series",
    "Session",
    "build_message",
    "make_session",
    "session_series",
    "typestore_for",
    "write_recording",
    "write_session_log",
]

FORMATS = ("mcap", "rosbag2-mcap", "rosbag2-sqlite3", "db3", "humble-rosbag2", "humble-db3", "rosbag1")
#: Formats that are a directory rather than one file.
DIRECTORY_FORMATS = ("rosbag2-mcap", "rosbag2-sqlite3", "humble-rosbag2")
SUFFIX = {"mcap": ".mcap", "db3": ".db3", "humble-db3": ".db3", "rosbag1": ".bag"}
OMNI_BUTTON = "omni_msgs/msg/OmniButtonEvent"
T0 = 1_700_000_000_000_000_000


@dataclass
class Series:
    """One topic's messages to write: ``messages`` are ``(log_time_ns, message as nested dicts)``."""

    topic: str
    msgtype: str
    messages: list[tuple[int, dict]]


# --------------------------------------------------------------------------------------------
# Typestores and messages
# --------------------------------------------------------------------------------------------


def typestore_for(ros1: bool, custom: dict[str, str] | None = None) -> Typestore:
    """The standard store (Noetic for ROS 1, Humble for ROS 2) with the shipped driver types
    (``pipeline/logs/msgdefs``) and ``custom`` types from msg text."""
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    texts = {name: f.read_text() for name, f in shipped_msg_files().items()} | (custom or {})
    types = {}
    for name, text in texts.items():
        types.update(get_types_from_msg(text, name))
    store.register(types)
    return store


_DTYPES = {
    "bool": np.bool_,
    "byte": np.uint8,
    "char": np.uint8,
    "int8": np.int8,
    "int16": np.int16,
    "int32": np.int32,
    "int64": np.int64,
    "uint8": np.uint8,
    "uint16": np.uint16,
    "uint32": np.uint32,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


def _value(store: Typestore, desc: tuple, value: Any, objects: bool) -> Any:
    """One field's value, complete: a nested message built, a numeric array typed for rosbags."""
    node, arg = desc
    if node == Nodetype.NAME:
        return build_message(store, arg, value or {}, objects=objects)
    if node == Nodetype.BASE:
        if value is not None:
            return value
        return "" if arg[0] == "string" else (False if arg[0] == "bool" else 0)
    (inner, iarg), size = arg
    items = list(value) if value is not None else [None] * (size if node == Nodetype.ARRAY else 0)
    if inner == Nodetype.BASE and iarg[0] in _DTYPES:
        arr = np.asarray([0 if v is None else v for v in items], _DTYPES[iarg[0]])
        return arr if objects else arr.tolist()
    return [_value(store, (inner, iarg), v, objects) for v in items]


def build_message(store: Typestore, msgtype: str, fields: dict, *, objects: bool) -> Any:
    """``fields`` completed with zero values: rosbags message objects, or plain dicts (mcap_ros2)."""
    _, defs = store.fielddefs[msgtype]
    unknown = set(fields) - {n for n, _ in defs}
    if unknown:
        raise KeyError(f"{msgtype} has no fields {sorted(unknown)}")
    done = {name: _value(store, desc, fields.get(name), objects) for name, desc in defs}
    return store.types[msgtype](**done) if objects else done


def _in_file_order(series: list[Series]) -> list[tuple[int, int, dict]]:
    """``(log_time, series index, message)`` of every message, in the one order all formats use.

    The series are merged by log time, stably: each keeps its own order even where its log times
    go backwards (a recorder's clock jump), so a reader's "file order" can be checked.
    """
    rows = [[(t, k, m) for t, m in s.messages] for k, s in enumerate(series)]
    return list(heapq.merge(*rows, key=lambda r: r[0]))


# --------------------------------------------------------------------------------------------
# Writers
# --------------------------------------------------------------------------------------------


def write_recording(
    path: str | Path,
    series: list[Series],
    fmt: str,
    *,
    custom: dict[str, str] | None = None,
    splits: int = 1,
    compress_messages: bool = False,
) -> Path:
    """Write ``series`` as ``fmt`` (:data:`FORMATS`) at ``path``; returns the file or directory.

    ``path`` is used as given for a directory format; a file format gets the format's suffix if
    ``path`` has another.  ``splits`` (rosbag2 formats) cuts the messages into that many split
    files in order; ``compress_messages`` turns on rosbag2's per-message zstd compression.
    """
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    path = Path(path)
    if fmt not in DIRECTORY_FORMATS and path.suffix != SUFFIX[fmt]:
        path = path.with_suffix(SUFFIX[fmt])
    path.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "mcap":
        _write_mcap_ros2(path, series, typestore_for(False, custom))
    elif fmt == "rosbag1":
        _write_rosbag1(path, series, typestore_for(True, custom))
    elif fmt in ("db3", "humble-db3"):
        with tempfile.TemporaryDirectory() as tmp:
            src = "humble-rosbag2" if fmt == "humble-db3" else "rosbag2-sqlite3"
            bag = write_recording(Path(tmp) / path.stem, series, src, custom=custom)
            shutil.move(str(next(bag.glob("*.db3"))), path)
    else:
        _write_rosbag2(path, series, fmt, typestore_for(False, custom), splits, compress_messages)
    return path


def _write_mcap_ros2(path: Path, series: list[Series], store: Typestore) -> None:
    with open(path, "wb") as fh:
        w = McapRos2Writer(fh, chunk_size=16 * 1024)
        schemas = {
            s.msgtype: w.register_msgdef(s.msgtype, store.generate_msgdef(s.msgtype, ros_version=2)[0])
            for s in series
        }
        for t, k, m in _in_file_order(series):
            s = series[k]
            msg = build_message(store, s.msgtype, m, objects=False)
            w.write_message(s.topic, schemas[s.msgtype], msg, log_time=t, publish_time=t)
        w.finish()


def _write_rosbag1(path: Path, series: list[Series], store: Typestore) -> None:
    with Rosbag1Writer(path) as w:
        w.chunk_threshold = 16 * 1024  # several chunks even for a short session
        conns = [w.add_connection(s.topic, s.msgtype, typestore=store) for s in series]
        for t, k, m in _in_file_order(series):
            msgtype = series[k].msgtype
            w.write(
                conns[k], t, store.serialize_ros1(build_message(store, msgtype, m, objects=True), msgtype)
            )


def _write_rosbag2(
    path: Path, series: list[Series], fmt: str, store: Typestore, splits: int, compress: bool
) -> None:
    plugin = StoragePlugin.MCAP if fmt == "rosbag2-mcap" else StoragePlugin.SQLITE3
    rows = _in_file_order(series)
    cuts = np.array_split(np.arange(len(rows)), splits)
    with tempfile.TemporaryDirectory() as tmp:
        infos = []
        for i, idx in enumerate(cuts):
            one = Path(tmp) / f"{path.name}_{i}"
            # Humble's QoS profiles are a YAML string, as version 8 writes them (9 writes a list).
            w = Rosbag2Writer(one, version=8 if fmt == "humble-rosbag2" else 9, storage_plugin=plugin)
            if compress:
                w.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
            with w:
                conns = [w.add_connection(s.topic, s.msgtype, typestore=store) for s in series]
                for j in idx:
                    t, k, m = rows[j]
                    obj = build_message(store, series[k].msgtype, m, objects=True)
                    w.write(conns[k], t, store.serialize_cdr(obj, series[k].msgtype))
            infos.append(yaml.safe_load((one / "metadata.yaml").read_text())["rosbag2_bagfile_information"])
            if fmt == "humble-rosbag2":
                _to_humble_db3(next(one.glob("*.db3")))
        path.mkdir(parents=True)
        for i, _ in enumerate(cuts):
            src = next(f for f in (Path(tmp) / f"{path.name}_{i}").iterdir() if f.name != "metadata.yaml")
            shutil.move(str(src), path / src.name)
    _write_metadata(path, infos, humble=fmt == "humble-rosbag2")


def _write_metadata(path: Path, infos: list[dict], *, humble: bool) -> None:
    """One ``metadata.yaml`` over the splits' own (rosbags writes one per bag)."""
    info = dict(infos[0])
    info["relative_file_paths"] = [i["relative_file_paths"][0] for i in infos]
    info["files"] = [f for i in infos for f in i["files"]]
    info["message_count"] = sum(i["message_count"] for i in infos)
    starts = [i["starting_time"]["nanoseconds_since_epoch"] for i in infos if i["message_count"]]
    ends = [
        i["starting_time"]["nanoseconds_since_epoch"] + i["duration"]["nanoseconds"]
        for i in infos
        if i["message_count"]
    ]
    if starts:
        info["starting_time"] = {"nanoseconds_since_epoch": min(starts)}
        info["duration"] = {"nanoseconds": max(ends) - min(starts)}
    topics = info["topics_with_message_count"] = [
        {**t, "topic_metadata": dict(t["topic_metadata"])} for t in infos[0]["topics_with_message_count"]
    ]
    for k, t in enumerate(topics):
        t["message_count"] = sum(i["topics_with_message_count"][k]["message_count"] for i in infos)
    if humble:
        info["version"] = 5
        info.pop("ros_distro", None)
        for t in topics:
            t["topic_metadata"].pop("type_description_hash", None)
    text = yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False)
    (path / "metadata.yaml").write_text(text)


def _to_humble_db3(db: Path) -> None:
    """Rewrite a rosbags-written ``.db3`` in place to Humble's layout (no message definitions)."""
    con = sqlite3.connect(db)
    con.executescript(
        """
        DROP TABLE message_definitions;
        DROP TABLE metadata;
        CREATE TABLE topics_humble(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
            serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
        INSERT INTO topics_humble SELECT id, name, type, serialization_format, offered_qos_profiles
            FROM topics;
        DROP TABLE topics;
        ALTER TABLE topics_humble RENAME TO topics;
        UPDATE schema SET schema_version = 3, ros_distro = 'humble';
        """
    )
    con.commit()
    con.execute("VACUUM")
    con.close()


# --------------------------------------------------------------------------------------------
# A haptic session
# --------------------------------------------------------------------------------------------


@dataclass
class Session:
    """One haptic session: pose samples and button events, optional wrench and joints.

    ``stamp_ns`` are the header stamps (the driver's clock); ``log_ns`` the recorder's log times of
    the same samples; ``button_log_ns`` the log times of the button events.
    """

    stamp_ns: np.ndarray
    log_ns: np.ndarray
    position: np.ndarray
    orientation: np.ndarray | None
    button_log_ns: np.ndarray
    pressed: np.ndarray
    wrench: np.ndarray | None = None
    joints: np.ndarray | None = None
    joint_names: tuple[str, ...] = ()
    frame_id: str = "phantom_base"


def make_session(
    n: int = 300,
    rate: float = 1000.0,
    *,
    offset_ns: int = 0,
    seed: int = 0,
    orientation: bool = True,
    wrench: bool = False,
    joints: bool = False,
) -> Session:
    """A smooth random session; ``offset_ns``: the driver clock's lead over the log clock."""
    rng = np.random.default_rng(seed)
    log_ns = T0 + np.round(np.arange(n) * 1e9 / rate).astype(np.int64) + rng.integers(0, 50_000, n)
    log_ns = np.sort(log_ns)
    t = (log_ns - T0) * 1e-9
    pos = np.column_stack([0.05 * np.sin(3 * t), 0.03 * np.cos(2 * t), 0.01 * t]) + rng.normal(
        0, 1e-5, (n, 3)
    )
    quat = rng.normal(size=(n, 4)) if orientation else None
    if quat is not None:
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    k = np.sort(rng.choice(np.arange(1, n - 1), 4, replace=False)) if n > 5 else np.arange(0)
    return Session(
        stamp_ns=log_ns + offset_ns - rng.integers(0, 20_000, n),  # a stamp precedes its receipt
        log_ns=log_ns,
        position=pos,
        orientation=quat,
        button_log_ns=log_ns[k] + 1,
        pressed=np.arange(len(k)) % 2 == 0,
        wrench=rng.normal(0, 1, (n, 3)) if wrench else None,
        joints=rng.normal(0, 1, (n, 3)) if joints else None,
        joint_names=("waist", "shoulder", "elbow") if joints else (),
    )


def _header(stamp: int, frame_id: str) -> dict:
    sec, nsec = divmod(int(stamp), 1_000_000_000)
    return {"stamp": {"sec": sec, "nanosec": nsec}, "frame_id": frame_id}


def session_series(s: Session, topics: Topics = Topics(), *, button: str = "bool") -> list[Series]:
    """The session as series: PoseStamped, the button as ``std_msgs/Bool`` or ``OmniButtonEvent``
    (``button="omni"``: ``grey_button`` carries the state), WrenchStamped, JointState."""
    quat = s.orientation if s.orientation is not None else np.tile([0.0, 0.0, 0.0, 1.0], (len(s.log_ns), 1))
    poses = [
        (
            int(t),
            {
                "header": _header(st, s.frame_id),
                "pose": {
                    "position": dict(zip("xyz", map(float, p))),
                    "orientation": dict(zip("xyzw", map(float, q))),
                },
            },
        )
        for t, st, p, q in zip(s.log_ns, s.stamp_ns, s.position, quat)
    ]
    out = [Series(topics.pose, "geometry_msgs/msg/PoseStamped", poses)]
    if topics.button:
        if button == "omni":
            events = [
                (int(t), {"grey_button": int(p), "white_button": 0})
                for t, p in zip(s.button_log_ns, s.pressed)
            ]
            out.append(Series(topics.button, OMNI_BUTTON, events))
        else:
            events = [(int(t), {"data": bool(p)}) for t, p in zip(s.button_log_ns, s.pressed)]
            out.append(Series(topics.button, "std_msgs/msg/Bool", events))
    if topics.wrench and s.wrench is not None:
        wr = [
            (
                int(t),
                {"header": _header(st, s.frame_id), "wrench": {"force": dict(zip("xyz", map(float, f)))}},
            )
            for t, st, f in zip(s.log_ns, s.stamp_ns, s.wrench)
        ]
        out.append(Series(topics.wrench, "geometry_msgs/msg/WrenchStamped", wr))
    if topics.joints and s.joints is not None:
        js = [
            (int(t), {"header": _header(st, ""), "name": list(s.joint_names), "position": q.tolist()})
            for t, st, q in zip(s.log_ns, s.stamp_ns, s.joints)
        ]
        out.append(Series(topics.joints, "sensor_msgs/msg/JointState", js))
    return out


def write_session_log(
    path: str | Path, s: Session, topics: Topics = Topics(), *, encoding: str = "cdr"
) -> Path:
    """The session through the project's :func:`write_log` (which logs every message at its stamp,
    and writes the identity orientation): compare it with a session whose ``log_ns == stamp_ns``.
    ``encoding="json"`` writes the JSON sample schema (the button state rides on every sample)."""
    origin = int(s.stamp_ns.min())
    log = HapticLog(
        path=str(path),
        t=(s.stamp_ns - origin) * 1e-9,
        position=s.position,
        force=s.wrench,
        joints=s.joints,
        joint_names=s.joint_names,
        button_t=(s.button_log_ns - origin) * 1e-9,
        button_pressed=s.pressed,
        time_origin_ns=origin,
    )
    write_log(path, log, topics, encoding=encoding, frame_id=s.frame_id, chunk_size=16 * 1024)
    return Path(path)
