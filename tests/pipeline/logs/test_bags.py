"""Every form a lab records (pipeline.logs.bags, pipeline.logs.typestore): the same session written by
each format's own writer reads into the same streams; splits, Humble's definition-less .db3, custom
types, every error by its message, and a fuzz over cut and damaged files that only ever gives
DataError."""

from __future__ import annotations

import builtins
import shutil
import sqlite3
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.writer import Writer as McapWriter
from numpy.testing import assert_array_equal
from rosbags.rosbag1 import Writer as Rosbag1Writer
from rosbags.typesys import Stores, get_typestore

from pipeline.logs.bags import open_bag
from pipeline.logs.cdr import MSGDEFS, decode_pose_cdr, encode_pose_cdr
from pipeline.logs.haptic_log import POSE_STAMPED, Topics
from pipeline.logs.json_codec import HAPTIC_SAMPLE_SCHEMA_NAME
from pipeline.logs.stream import BagData, TopicStream
from pipeline.logs.typestore import decoder_for, msg_files, shipped_msg_files
from pipeline.runtime.errors import DataError
from tests.bag_fixtures import (
    FORMATS,
    OMNI_BUTTON,
    Series,
    Session,
    make_session,
    session_series,
    write_recording,
    write_session_log,
)

TOPICS = Topics(wrench="/phantom/wrench", joints="/phantom/joint_states")
FORMAT_OF = {
    "mcap": "mcap",
    "rosbag2-mcap": "rosbag2-mcap",
    "rosbag2-sqlite3": "rosbag2-sqlite3",
    "db3": "db3",
    "humble-rosbag2": "rosbag2-sqlite3",
    "humble-db3": "db3",
    "rosbag1": "rosbag1",
}
PEN_STATE = "lab_msgs/msg/PenState"
PEN_STATE_MSG = "std_msgs/Header header\nlab_msgs/Tip tip\nuint8 pressure\n"
TIP_MSG = "float64 x\nfloat64 y\nfloat64 z\n"


@pytest.fixture(scope="module")
def session() -> Session:
    # A driver clock 2.5 s ahead of the log clock, so stamps and log times cannot be confused.
    return make_session(n=120, offset_ns=2_500_000_123, wrench=True, joints=True)


@pytest.fixture(scope="module")
def written(session, tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("formats")
    return {fmt: write_recording(root / fmt, session_series(session, TOPICS), fmt) for fmt in FORMATS}


def _stamps(stream: TopicStream) -> np.ndarray:
    return np.array([m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in stream.messages()])


def assert_session(bag: BagData, s: Session, topics: Topics = TOPICS, *, orientation: bool = True) -> None:
    """The bag holds the session, sample for sample, in file order."""
    pose = bag.topics[topics.pose]
    assert pose.msgtype == POSE_STAMPED
    assert pose.log_time.dtype == np.int64
    assert_array_equal(pose.log_time, s.log_ns)
    assert_array_equal(_stamps(pose), s.stamp_ns)
    msgs = pose.messages()
    p = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in msgs])
    assert_array_equal(p, s.position)
    if orientation:
        q = np.array(
            [
                [m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w]
                for m in msgs
            ]
        )
        assert_array_equal(q, s.orientation)
    button = bag.topics[topics.button]
    assert_array_equal(button.log_time, s.button_log_ns)
    assert [bool(m.data) for m in button.messages()] == list(s.pressed)
    if topics.wrench and s.wrench is not None:
        f = [
            [m.wrench.force.x, m.wrench.force.y, m.wrench.force.z]
            for m in bag.topics[topics.wrench].messages()
        ]
        assert_array_equal(f, s.wrench)
    if topics.joints and s.joints is not None:
        js = bag.topics[topics.joints].messages()
        assert_array_equal([list(m.position) for m in js], s.joints)
        assert all(list(m.name) == list(s.joint_names) for m in js)
    assert bag.counts[topics.pose] == len(s.log_ns)


# --------------------------------------------------------------------------------------------
# The same session in every format
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", FORMATS)
def test_every_format_reads_into_the_same_streams(fmt, written, session):
    bag = open_bag(written[fmt])
    assert bag.format == FORMAT_OF[fmt]
    assert bag.broken is None
    assert_session(bag, session)
    enc = bag.topics[TOPICS.pose].encoding
    assert enc == ("ros1" if fmt == "rosbag1" else "cdr")
    if enc == "cdr":  # the vectorised PoseStamped path reads every writer's CDR
        fast = decode_pose_cdr(bag.topics[TOPICS.pose].raw)
        assert fast is not None
        assert_array_equal(fast[0], session.stamp_ns)
        assert_array_equal(fast[1], session.position)


def test_the_project_writer_reads_like_rosbags_writer(tmp_path):
    s = make_session(n=80, orientation=False)
    s.stamp_ns = s.log_ns.copy()  # write_log logs every message at its stamp
    ours = open_bag(write_session_log(tmp_path / "ours.mcap", s))
    theirs = open_bag(write_recording(tmp_path / "theirs", session_series(s), "rosbag2-mcap"))
    for bag in (ours, theirs):
        assert_session(bag, s, Topics(), orientation=False)
    assert ours.topics["/phantom/pose"].raw == theirs.topics["/phantom/pose"].raw  # byte for byte


def test_every_cdr_format_holds_the_same_bytes(written):
    """mcap-ros2-support's and rosbags' encoders agree, and no reader alters a message."""
    bags = {fmt: open_bag(written[fmt]) for fmt in FORMATS if fmt != "rosbag1"}
    for topic in (TOPICS.pose, TOPICS.button, TOPICS.wrench, TOPICS.joints):
        raws = {fmt: bag.topics[topic].raw for fmt, bag in bags.items()}
        assert all(r == raws["mcap"] for r in raws.values()), topic


def test_file_order_is_kept_when_the_log_clock_goes_back(tmp_path):
    s = make_session(n=40)
    s.log_ns[20:] -= 5_000_000  # the recorder's clock stepped back 5 ms
    for fmt in ("mcap", "rosbag2-mcap", "db3", "rosbag1"):
        bag = open_bag(write_recording(tmp_path / fmt, session_series(s), fmt))
        assert_array_equal(bag.topics["/phantom/pose"].log_time, s.log_ns, err_msg=fmt)
        assert_array_equal(_stamps(bag.topics["/phantom/pose"]), s.stamp_ns, err_msg=fmt)


@pytest.mark.parametrize("fmt", ["rosbag2-mcap", "rosbag2-sqlite3"])
def test_split_rosbag2_reads_its_files_in_metadata_order(fmt, tmp_path, session):
    bag_dir = write_recording(tmp_path / "split", session_series(session, TOPICS), fmt, splits=3)
    # Rename the splits so that name order is the reverse of the recording's order.
    meta = yaml.safe_load((bag_dir / "metadata.yaml").read_text())
    info = meta["rosbag2_bagfile_information"]
    names = []
    for k, old in enumerate(info["relative_file_paths"]):
        new = f"{'cba'[k]}{Path(old).suffix}"
        (bag_dir / old).rename(bag_dir / new)
        names.append(new)
    info["relative_file_paths"] = names
    (bag_dir / "metadata.yaml").write_text(yaml.safe_dump(meta))
    bag = open_bag(bag_dir)
    assert [Path(f).name for f in bag.files] == names
    assert_session(bag, session)


@pytest.mark.parametrize("fmt", ["rosbag2-mcap", "rosbag2-sqlite3"])
def test_per_message_compression_is_undone(fmt, tmp_path, session):
    bag = open_bag(
        write_recording(tmp_path / "z", session_series(session, TOPICS), fmt, compress_messages=True)
    )
    assert bag.metadata["compression_mode"] == "message"
    assert_session(bag, session)


def test_only_the_topics_asked_for_are_loaded(written, session):
    bag = open_bag(written["rosbag1"], topics=[TOPICS.pose])
    assert set(bag.topics) == {TOPICS.pose, TOPICS.button, TOPICS.wrench, TOPICS.joints}
    assert bag.counts[TOPICS.button] == len(session.pressed)
    assert len(bag.topics[TOPICS.button]) == 0
    assert bag.types()[TOPICS.wrench] == "geometry_msgs/msg/WrenchStamped"
    assert len(bag.topics[TOPICS.pose]) == len(session.log_ns)


def test_a_topic_over_two_mcap_channels_is_one_stream_merged_by_log_time(tmp_path):
    p = tmp_path / "two.mcap"
    with open(p, "wb") as fh:
        w = McapWriter(fh)
        w.start(profile="ros2")
        sid = w.register_schema("std_msgs/msg/Bool", "ros2msg", MSGDEFS["std_msgs/msg/Bool"].encode())
        a, b = (w.register_channel("/phantom/button", "cdr", sid) for _ in range(2))
        for t, ch, v in ((30, a, 1), (10, b, 0), (40, b, 1), (20, a, 0)):  # channel a's clock goes back
            w.add_message(ch, log_time=t, data=b"\x00\x01\x00\x00" + bytes([v]), publish_time=t)
        w.finish()
    stream = open_bag(p).topics["/phantom/button"]
    assert list(stream.log_time) == [10, 30, 20, 40]  # a's own order (30, 20) kept; b's merged in
    assert [m.data for m in stream.messages()] == [False, True, False, True]


def test_a_ros1_topic_over_two_connections_is_one_stream_in_file_order(tmp_path):
    store = get_typestore(Stores.ROS1_NOETIC)
    bool_t = store.types["std_msgs/msg/Bool"]
    with Rosbag1Writer(tmp_path / "two.bag") as w:
        a = w.add_connection("/phantom/button", "std_msgs/msg/Bool", typestore=store, callerid="/a")
        b = w.add_connection("/phantom/button", "std_msgs/msg/Bool", typestore=store, callerid="/b")
        for t, conn, v in ((30, a, True), (10, b, False), (40, b, True), (20, a, False)):
            w.write(conn, t, store.serialize_ros1(bool_t(data=v), "std_msgs/msg/Bool"))
    bag = open_bag(tmp_path / "two.bag")
    stream = bag.topics["/phantom/button"]
    assert bag.counts["/phantom/button"] == 4
    assert list(stream.log_time) == [30, 10, 40, 20]  # as written, not rosbags' time order
    assert [m.data for m in stream.messages()] == [True, False, True, False]


def test_mcap_without_schema_text_or_with_a_foreign_encoding(tmp_path, session):
    p = tmp_path / "bare.mcap"
    with open(p, "wb") as fh:
        w = McapWriter(fh)
        w.start(profile="ros2")
        sid = w.register_schema(POSE_STAMPED, "ros2msg", b"")  # a writer that left the text out
        pose = w.register_channel("/phantom/pose", "cdr", sid)
        proto = w.register_channel("/camera", "protobuf", w.register_schema("foo.Image", "protobuf", b"\x00"))
        for t, data in zip(session.log_ns, encode_pose_cdr(session.stamp_ns, session.position, "base")):
            w.add_message(pose, log_time=int(t), data=data, publish_time=int(t))
        w.add_message(
            proto, log_time=int(session.log_ns[0]), data=b"\x01", publish_time=int(session.log_ns[0])
        )
        w.finish()
    bag = open_bag(p, topics=["/phantom/pose"])  # the standard definition, from rosbags' store
    assert_array_equal(_stamps(bag.topics["/phantom/pose"]), session.stamp_ns)
    assert bag.topics["/camera"].msgtype == "foo.Image"
    with pytest.raises(DataError, match=r"bare.mcap: topic /camera: unknown message encoding 'protobuf'"):
        open_bag(p)


def test_json_mcap_decodes_into_attribute_objects(tmp_path):
    s = make_session(n=30, orientation=False)
    s.stamp_ns = s.log_ns.copy()
    stream = open_bag(write_session_log(tmp_path / "json.mcap", s, encoding="json")).topics["/phantom/pose"]
    assert (stream.encoding, stream.msgtype) == ("json", HAPTIC_SAMPLE_SCHEMA_NAME)
    m = stream.messages()[3]
    assert m.position == list(s.position[3]) and m.stamp.sec * 10**9 + m.stamp.nanosec == s.stamp_ns[3]
    assert m.buttons.data is bool(s.pressed[0] and s.button_log_ns[0] <= s.stamp_ns[3])


# --------------------------------------------------------------------------------------------
# Definitions: Humble's .db3, shipped driver types, the user's msg_paths
# --------------------------------------------------------------------------------------------


def test_humble_db3_has_no_definitions_and_reads_standard_and_shipped_types(tmp_path, session):
    series = session_series(session, button="omni")
    for fmt in ("humble-db3", "humble-rosbag2"):
        p = write_recording(tmp_path / fmt, series, fmt)
        db = p if p.is_file() else next(p.glob("*.db3"))
        tables = {r[0] for r in sqlite3.connect(db).execute("SELECT name FROM sqlite_master")}
        assert "message_definitions" not in tables
        assert b"grey_button" not in db.read_bytes() and b"Pose pose" not in db.read_bytes()
        bag = open_bag(p)
        assert_array_equal(_stamps(bag.topics["/phantom/pose"]), session.stamp_ns)
        button = bag.topics["/phantom/button"]
        assert button.msgtype == OMNI_BUTTON
        assert [m.grey_button for m in button.messages()] == [int(v) for v in session.pressed]
        assert "int32 grey_button" in button.definition  # generated from the shipped file


def test_shipped_definitions_cover_the_drivers():
    assert {
        "omni_msgs/msg/OmniButtonEvent",
        "omni_msgs/msg/OmniState",
        "omni_msgs/msg/OmniFeedback",
        "phantom_omni/msg/PhantomButtonEvent",
        "geomagic_control/msg/DeviceButtonEvent",
        "geomagic_control/msg/DeviceFeedback",
    } <= set(shipped_msg_files())
    for name in shipped_msg_files():
        assert decoder_for(name, "cdr").origin.startswith("the shipped")


def _pen_series(session: Session) -> list[Series]:
    pen = [
        (int(t), {"header": {"stamp": {"sec": 1, "nanosec": k}}, "tip": {"x": float(k)}, "pressure": k % 256})
        for k, t in enumerate(session.log_ns)
    ]
    return [*session_series(session), Series("/pen", PEN_STATE, pen)]


def _msg_dir(root: Path) -> Path:
    d = root / "ws" / "src" / "lab_msgs" / "msg"
    d.mkdir(parents=True)
    (d / "PenState.msg").write_text(PEN_STATE_MSG)
    (d / "Tip.msg").write_text(TIP_MSG)
    return d


def test_unknown_custom_type_names_the_type_and_msg_paths_then_reads_with_them(tmp_path, session):
    custom = {"lab_msgs/msg/Tip": TIP_MSG, PEN_STATE: PEN_STATE_MSG}
    p = write_recording(tmp_path / "pen", _pen_series(session), "humble-db3", custom=custom)
    with pytest.raises(
        DataError, match=rf"pen.db3: topic /pen: unknown message type {PEN_STATE}.*data\.msg_paths"
    ):
        open_bag(p)
    bag = open_bag(p, topics=["/phantom/pose"])  # a topic nobody asked for does not fail the file
    with pytest.raises(DataError, match=PEN_STATE):
        bag.topics["/pen"].decode(b"\x00\x01\x00\x00")
    msg_dir = _msg_dir(tmp_path)
    for paths in ([msg_dir], [tmp_path / "ws"], [msg_dir / "PenState.msg", msg_dir / "Tip.msg"]):
        pen = open_bag(p, msg_paths=paths).topics["/pen"].messages()
        assert [m.tip.x for m in pen] == list(map(float, range(len(session.log_ns))))
    with pytest.raises(
        DataError, match=r"unknown message type lab_msgs/msg/Tip \(needed by lab_msgs/msg/PenState\)"
    ):
        open_bag(p, msg_paths=[msg_dir / "PenState.msg"])


def test_msg_paths_come_before_the_shipped_definitions(tmp_path, session):
    d = tmp_path / "fork" / "omni_msgs" / "msg"
    d.mkdir(parents=True)
    (d / "OmniButtonEvent.msg").write_text("int32 grey_button\nint32 white_button\nint32 third_button\n")
    assert msg_files([tmp_path / "fork"])[OMNI_BUTTON] == d / "OmniButtonEvent.msg"
    p = write_recording(tmp_path / "b", session_series(session, button="omni"), "humble-db3")
    with pytest.raises(DataError, match=rf"topic /phantom/button: message #0 .*{OMNI_BUTTON}.*{d}"):
        open_bag(p, msg_paths=[d]).topics["/phantom/button"].messages()


def test_bad_msg_paths_are_refused(tmp_path):
    with pytest.raises(DataError, match="data.msg_paths entry does not exist"):
        msg_files([tmp_path / "nope"])
    (tmp_path / "X.msg").write_text("int32 a\n")
    with pytest.raises(DataError, match=r"not <pkg>/msg/<Type>\.msg"):
        msg_files([tmp_path / "X.msg"])


# --------------------------------------------------------------------------------------------
# Errors, each by its message
# --------------------------------------------------------------------------------------------


def test_missing_path(tmp_path):
    with pytest.raises(DataError, match=r"nope.bag: no such file or directory"):
        open_bag(tmp_path / "nope.bag")


def test_unknown_extension_lists_the_accepted_forms(tmp_path):
    (tmp_path / "log.txt").write_text("hello")
    with pytest.raises(DataError, match=r"log.txt: unknown kind.*\.mcap.*rosbag2 directory.*\.db3.*\.bag"):
        open_bag(tmp_path / "log.txt")


def test_permission_denied_is_named(tmp_path, written, monkeypatch):
    target = str(written["rosbag1"])
    real_open = builtins.open

    def refusing_open(file, *args, **kwargs):
        if str(file) == target:
            raise PermissionError(13, "Permission denied", target)
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", refusing_open)
    with pytest.raises(DataError, match=r"rosbag1.bag: permission denied"):
        open_bag(target)


def test_a_directory_without_metadata(tmp_path, written):
    (tmp_path / "empty").mkdir()
    with pytest.raises(DataError, match=r"empty: not a rosbag2 directory: no metadata.yaml"):
        open_bag(tmp_path / "empty")
    d = tmp_path / "orphans"
    shutil.copytree(written["rosbag2-mcap"], d)
    (d / "metadata.yaml").unlink()
    with pytest.raises(
        DataError, match=r"no metadata.yaml, so the order of its split files .*rosbag2-mcap_0.mcap"
    ):
        open_bag(d)


def test_bad_metadata(tmp_path, written):
    d = tmp_path / "bag"
    shutil.copytree(written["rosbag2-sqlite3"], d)
    (d / "rosbag2-sqlite3_0.db3").unlink()
    with pytest.raises(DataError, match=r"lists split file rosbag2-sqlite3_0.db3, which is missing"):
        open_bag(d)
    (d / "metadata.yaml").write_text("rosbag2_bagfile_information: [")
    with pytest.raises(DataError, match=r"metadata.yaml: not valid YAML"):
        open_bag(d)
    (d / "metadata.yaml").write_text(
        "rosbag2_bagfile_information:\n  storage_identifier: hdf5\n  relative_file_paths: []\n"
    )
    with pytest.raises(DataError, match=r"unknown storage_identifier 'hdf5'"):
        open_bag(d)


def test_corrupt_sqlite(tmp_path):
    (tmp_path / "junk.db3").write_bytes(b"this is not sqlite at all, just text" * 50)
    with pytest.raises(DataError, match=r"junk.db3: not a database"):
        open_bag(tmp_path / "junk.db3")
    (tmp_path / "empty.db3").write_bytes(b"")
    with pytest.raises(DataError, match=r"empty.db3: empty file"):
        open_bag(tmp_path / "empty.db3")
    sqlite3.connect(tmp_path / "other.db3").execute("CREATE TABLE t(x)").connection.commit()
    with pytest.raises(DataError, match=r"other.db3: an sqlite3 database but not a rosbag2 bag"):
        open_bag(tmp_path / "other.db3")


def test_a_message_that_fails_to_decode_is_located(tmp_path, written, session):
    p = tmp_path / "bad.db3"
    shutil.copy(written["db3"], p)
    con = sqlite3.connect(p)
    (tid,) = con.execute("SELECT id FROM topics WHERE name = '/phantom/pose'").fetchone()
    (mid,) = con.execute(
        "SELECT id FROM messages WHERE topic_id = ? ORDER BY id LIMIT 1 OFFSET 7", (tid,)
    ).fetchone()
    con.execute("UPDATE messages SET data = ? WHERE id = ?", (b"\x00\x01\x00\x00\x01\x02", mid))
    con.commit()
    con.close()
    stream = open_bag(p).topics["/phantom/pose"]
    t = f"{session.log_ns[7] // 10**9}.{session.log_ns[7] % 10**9:09d}"
    with pytest.raises(
        DataError,
        match=rf"bad.db3: topic /phantom/pose: message #7 \(log time {t} s\): cannot decode {POSE_STAMPED}",  # noqa: E501
    ):
        stream.messages()


def test_truncated_and_corrupt_bags(tmp_path, written):
    raw = written["rosbag1"].read_bytes()
    (tmp_path / "cut.bag").write_bytes(raw[: len(raw) // 2])
    with pytest.raises(
        DataError, match=r"cut.bag: truncated ROS 1 bag: its index should start at byte offset \d+"
    ):
        open_bag(tmp_path / "cut.bag")
    (tmp_path / "text.bag").write_bytes(b"hello world, not a bag")
    with pytest.raises(DataError, match=r"text.bag: not a ROS 1 bag"):
        open_bag(tmp_path / "text.bag")
    unindexed = bytearray(raw)
    pos = raw.index(b"index_pos=") + len(b"index_pos=")
    unindexed[pos : pos + 8] = struct.pack("<Q", 0)
    (tmp_path / "active.bag").write_bytes(bytes(unindexed))
    with pytest.raises(DataError, match=r"active.bag: unindexed ROS 1 bag.*rosbag reindex"):
        open_bag(tmp_path / "active.bag")
    damaged = bytearray(raw)
    op = raw.index(b"op=\x02", 4096) + 3  # the first message record's opcode, inside the first chunk
    damaged[op] = 0x09
    (tmp_path / "damaged.bag").write_bytes(bytes(damaged))
    with pytest.raises(DataError, match=r"damaged.bag: corrupt ROS 1 bag: the chunk at byte offset \d+"):
        for s in open_bag(tmp_path / "damaged.bag").topics.values():
            s.messages()


def test_truncated_split_is_salvaged_or_refused(tmp_path, session):
    bag_dir = write_recording(tmp_path / "cut", session_series(session, TOPICS), "rosbag2-mcap", splits=3)
    middle = bag_dir / "cut_1.mcap"
    middle.write_bytes(middle.read_bytes()[:-3000])
    with pytest.warns(UserWarning) as record:
        bag = open_bag(bag_dir)
    assert all(r.filename == __file__ for r in record)  # the warnings point at the caller
    assert "truncated" in bag.broken and "cut_2.mcap" in bag.broken and "were not read" in bag.broken
    assert [Path(f).name for f in bag.files] == ["cut_0.mcap", "cut_1.mcap"]
    n = len(bag.topics[TOPICS.pose])
    assert 0 < n < len(session.log_ns)
    assert_array_equal(bag.topics[TOPICS.pose].log_time, session.log_ns[:n])
    with pytest.raises(DataError, match=r"cut_1.mcap: truncated MCAP file.*on_truncated='refuse'"):
        open_bag(bag_dir, on_truncated="refuse")
    with pytest.raises(ValueError, match="on_truncated"):
        open_bag(bag_dir, on_truncated="ignore")


# --------------------------------------------------------------------------------------------
# Fuzz: cut and damaged files give DataError (or a successful read), never another exception
# --------------------------------------------------------------------------------------------

FUZZ = 30


@pytest.fixture(scope="module")
def fuzz_sources(tmp_path_factory) -> dict[str, bytes]:
    root = tmp_path_factory.mktemp("fuzz")
    s = make_session(n=60, seed=3)
    series = session_series(s, button="omni")
    out = {}
    for fmt, name in (("rosbag1", "f.bag"), ("db3", "f.db3"), ("rosbag2-mcap", "f")):
        p = write_recording(root / name, series, fmt)
        out[fmt] = (p if p.is_file() else next(p.glob("*.mcap"))).read_bytes()
    return out


def _cases(seed: int) -> list[tuple[str, int, int]]:
    rng = np.random.default_rng(seed)
    return [
        ("cut" if k % 2 == 0 else "flip", int(rng.integers(1 << 30)), int(rng.integers(1, 256)))
        for k in range(FUZZ)
    ]


@pytest.mark.parametrize("fmt", ["rosbag1", "db3", "rosbag2-mcap"])
def test_fuzz_only_dataerror_comes_out(fmt, fuzz_sources, tmp_path):
    raw = fuzz_sources[fmt]
    for k, (kind, where, value) in enumerate(_cases(len(raw))):
        if kind == "cut":
            data = raw[: where % len(raw)]
        else:
            buf = bytearray(raw)
            buf[where % len(raw)] ^= value
            data = bytes(buf)
        if fmt == "rosbag2-mcap":
            d = tmp_path / f"case{k}"
            d.mkdir()
            (d / "f_0.mcap").write_bytes(data)
            (d / "metadata.yaml").write_text(
                "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n"
                "  relative_file_paths: [f_0.mcap]\n"
            )
            target = d
        else:
            target = tmp_path / f"case{k}{'.bag' if fmt == 'rosbag1' else '.db3'}"
            target.write_bytes(data)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a salvage warns
                bag = open_bag(target)
                for stream in bag.topics.values():
                    stream.messages()
        except DataError:
            pass
