"""What ``data.files`` names (pipeline.logs.sources): files, directories, globs, each read once, each its
own case, and every wrong path refused by name."""

from __future__ import annotations

import os
import shutil

import pytest

from pipeline.logs.sources import expand
from pipeline.runtime.errors import DataError
from tests._data_helpers import write_cdr_file


@pytest.fixture(scope="module")
def log_file(tmp_path_factory):
    return write_cdr_file(tmp_path_factory.mktemp("sources") / "session.mcap")


def _copy(src, dst):
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src, dst)
    return dst


def test_a_file_is_read_once_however_it_is_spelt(tmp_path, log_file):
    f = _copy(log_file, tmp_path / "a" / "b.mcap")
    (tmp_path / "link.mcap").symlink_to(f)
    spellings = [
        f,
        tmp_path / "a" / ".." / "a" / "b.mcap",
        str(tmp_path / "a" / "*.mcap"),
        tmp_path / "link.mcap",
    ]
    recordings = expand(spellings)
    assert [r.path for r in recordings] == [f]
    assert recordings[0].case == "b"


def test_same_name_in_two_folders_gives_two_cases(tmp_path, log_file):
    a = _copy(log_file, tmp_path / "day1" / "session.mcap")
    b = _copy(log_file, tmp_path / "day2" / "session.mcap")
    c = _copy(log_file, tmp_path / "day2" / "other.mcap")
    recordings = expand([str(tmp_path / "day*" / "*.mcap")])
    assert {r.path: r.case for r in recordings} == {a: "day1-session", b: "day2-session", c: "other"}


def test_one_name_twice_in_one_folder_is_refused_naming_both(tmp_path, log_file):
    a = _copy(log_file, tmp_path / "s.mcap")
    b = _copy(log_file, tmp_path / "s.bag")
    with pytest.raises(DataError, match=rf"{a} and {b} would both be case 's'"):
        expand([a, b])


def test_directories_stand_for_the_recordings_below(tmp_path, log_file):
    bag = tmp_path / "lab" / "rosbag2_2026_12_01"
    _copy(log_file, bag / "rosbag2_2026_12_01_0.mcap")
    _copy(log_file, bag / "rosbag2_2026_12_01_1.mcap")
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    loose = _copy(log_file, tmp_path / "lab" / "extra" / "loose.mcap")
    (tmp_path / "lab" / "notes.txt").write_text("not a recording")
    recordings = expand([tmp_path / "lab"])
    assert [(r.path, r.case) for r in recordings] == [(loose, "loose"), (bag, "rosbag2_2026_12_01")]
    # a split file (named or globbed) stands for its rosbag2 directory
    assert [r.path for r in expand([str(bag / "*.mcap")])] == [bag]


@pytest.mark.parametrize(
    ("item", "message"),
    [
        (
            "missing.mcap",
            r"missing.mcap: no such file or directory; expected an \.mcap, \.db3 or ROS 1 \.bag",
        ),
        ("*.nothing", r"the pattern '.*\*\.nothing' matches no recording"),
        ("notes.txt", r"notes.txt: unknown kind of file '\.txt'"),
        ("empty_dir", r"empty_dir: a directory with no recording in it"),
    ],
)
def test_wrong_paths_are_refused_by_name(tmp_path, item, message):
    (tmp_path / "notes.txt").write_text("x")
    (tmp_path / "empty_dir").mkdir()
    with pytest.raises(DataError, match=message):
        expand([str(tmp_path / item)])


def test_empty_list_is_refused():
    with pytest.raises(DataError, match="data.files is empty"):
        expand([])


def test_unreadable_file_is_refused_by_name(tmp_path, log_file, monkeypatch):
    f = _copy(log_file, tmp_path / "locked.mcap")
    if os.geteuid() == 0:  # root reads anything: make the check see what another user would
        monkeypatch.setattr(os, "access", lambda p, mode: str(p) != str(f))
    else:
        f.chmod(0)
    with pytest.raises(DataError, match=r"locked.mcap: permission denied"):
        expand([f])
