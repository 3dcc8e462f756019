"""``python -m pipeline.tools.inspect_logs``: on every committed log and on recordings of every form, the
topics, the
clock offset, the demonstrations the config would cut, and a figure; bad input exits 2 with a message."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

from pipeline.datagen.touch_bag import write_touch_bag
from pipeline.logs.haptic_log import Topics
from pipeline.logs.sources import expand
from pipeline.tools.inspect_logs import main
from tests.bag_fixtures import FORMATS, make_session, session_series, write_recording
from tests.conftest import REPO, env

#: Demonstrations per committed log (data/README.md).
EXPECTED = {"lasa": 7, "letters": 3, "obstacle": 3, "json_example": 7}


@pytest.fixture(autouse=True)
def _in_repo(monkeypatch):
    monkeypatch.chdir(REPO)  # the committed logs are named as a user in the repository names them


def _run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_every_committed_log(capsys, tmp_path):
    code, out, err = _run(capsys, "data/*/*.mcap", "data.button_field=data", "--figures", str(tmp_path))
    assert code == 0, err
    blocks = out.split("== ")[1:]
    assert len(blocks) == len(expand("data/*/*.mcap")) == 40
    for block in blocks:
        path = block.split()[0]
        folder = path.split("/")[1]
        if folder == "json_example":  # its samples' button is 'grey': named, not guessed
            assert "buttons have no key 'data'; they have ['grey']" in block
            continue
        assert "geometry_msgs/msg/PoseStamped" in block and "std_msgs/msg/Bool" in block
        assert f"demonstrations (button): {EXPECTED[folder]}" in block, block
        assert (tmp_path / f"{block.split('(case ')[1].split(')')[0]}.png").stat().st_size > 10_000


def test_the_json_example_by_its_documented_command(capsys, tmp_path):
    code, out, _ = _run(capsys, "data/json_example/lasa_Angle.mcap", "data=json_example", "--no-figures")
    assert code == 0
    assert "demonstrations (button): 7" in out
    assert "idmp/HapticSample" in out


@pytest.mark.parametrize("fmt", FORMATS)
def test_every_form_of_recording(capsys, tmp_path, fmt):
    s = make_session(3000, seed=1, offset_ns=-2_000_000_000)
    path = write_recording(tmp_path / "session", session_series(s), fmt)
    code, out, err = _run(capsys, str(path), "--figures", str(tmp_path / "fig"))
    assert code == 0, err
    assert re.search(
        r"/phantom/pose\s+geometry_msgs/msg/PoseStamped\s+3000\s+\d+\.\d\s+-2\.0000\d\d s", out
    ), out
    assert "demonstrations (button): 2" in out
    assert "header stamps - log time: -2.0000" in out
    assert (tmp_path / "fig" / "session.png").exists()


def test_kept_demonstrations_follow_data_demos(capsys):
    code, out, _ = _run(capsys, "data/letters/A.mcap", "data.demos=[1]", "--no-figures")
    assert code == 0
    kept = re.findall(r"^\s+(\d)\s+(yes|no)\s", out, flags=re.M)
    assert kept == [("0", "no"), ("1", "yes"), ("2", "no")]


def test_a_wrong_topic_is_shown_not_a_traceback(capsys):
    code, out, err = _run(capsys, "data/letters/A.mcap", "data.topics.pose=/touch/pose", "--no-figures")
    assert code == 2  # nothing to cut: the run would fail too
    assert "/phantom/pose" in out  # the container is still described
    assert (
        "cannot read demonstrations with this config" in out and "pose topic '/touch/pose' not found" in out
    )
    assert err.splitlines()[-1].startswith(
        "error: no demonstration could be cut with this config: "
        "data/letters/A.mcap: pose topic '/touch/pose' not found"
    )
    assert "Set data.topics.pose" in err.splitlines()[-1] and "Traceback" not in err


def test_a_wrong_button_field_exits_2_naming_the_key(capsys, tmp_path):
    bag = write_touch_bag(tmp_path / "touch")
    code, out, err = _run(capsys, str(bag), "--no-figures")
    assert code == 2
    assert "cannot read demonstrations with this config" in out and "omni_msgs/msg/OmniButtonEvent" in out
    last = err.splitlines()[-1]
    head = f"error: no demonstration could be cut with this config: {bag}: topic /phantom/button"
    assert last.startswith(head)
    assert last.endswith("it has fields: grey_button, white_button (set data.button_field)"), last


def test_data_demos_keeping_none_exits_2_naming_the_key(capsys):
    code, out, err = _run(capsys, "data/letters/A.mcap", "data.demos=[7]", "--no-figures")
    assert code == 2
    assert "demonstrations (button): 3" in out  # the normal report first
    assert err.splitlines()[-1] == (
        "error: no demonstration could be cut with this config: data/letters/A.mcap: 3 demonstration(s) "
        "cut (indices 0..2), but data.demos=[7] keeps none of them"
    )


def _still_pen_bag(path):
    """A pen that never moves and no button: motion onset finds nothing."""
    s = make_session(500, seed=2)
    s.position = np.tile([0.01, 0.02, 0.03], (500, 1))
    return write_recording(path, session_series(s, Topics(button=None)), "rosbag2-mcap")


def test_no_demonstration_cut_exits_2_with_its_reason_last(tmp_path):
    """As a user runs it: the normal report on stdout, exit 2, and the reason and keys as the last line."""
    bag = _still_pen_bag(tmp_path / "still")
    r = subprocess.run(
        [sys.executable, "-m", "pipeline.tools.inspect_logs", str(bag), "--no-figures"],
        cwd=REPO,
        env=env(),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2, r.stderr
    assert "/phantom/pose" in r.stdout and "demonstrations: none cut:" in r.stdout
    last = r.stderr.splitlines()[-1]
    assert last.startswith(f"error: no demonstration could be cut with this config: {bag}: no demonstration ")
    assert last.endswith(
        "; no button events on /phantom/button (field data), so it was cut at motion onset: look at "
        "data.topics.button and data.button_field"
    ), last
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["missing.mcap"], "missing.mcap: no such file or directory"),
        (["data.button_field=grey"], "no recording named"),
    ],
)
def test_bad_input_exits_2_with_a_message(args, message):
    r = subprocess.run(
        [sys.executable, "-m", "pipeline.tools.inspect_logs", *args],
        cwd=REPO,
        env=env(),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert message in r.stderr and "Traceback" not in r.stderr


def test_a_joints_only_view_of_a_touch_bag(capsys, tmp_path):
    """The Touch driver's bag read through its joint states (as a joints-only driver would give it)."""
    bag = write_touch_bag(tmp_path / "touch")
    code, out, err = _run(
        capsys,
        str(bag),
        "data.button_field=grey_button",
        "data.kinematics=geomagic_touch",
        "data.topics.joints=/phantom/joint_states",
        "data.topics.pose=/nothing",
        "--no-figures",
    )
    assert code == 0, err
    assert "pose from: forward kinematics (geomagic_touch) of /phantom/joint_states" in out
    assert "demonstrations (button): 3" in out
