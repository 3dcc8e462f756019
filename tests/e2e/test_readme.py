"""The README's library quick start runs as written."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

from tests.conftest import env

README = Path(__file__).resolve().parents[2] / "README.md"


def test_library_quick_start_runs(tmp_path, monkeypatch):
    text = README.read_text(encoding="utf-8")
    code = text[text.index("## Library quick start") :].split("```python", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)  # it saves skill.npz
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["skill"].n_increments_ == 30 and (tmp_path / "skill.npz").exists()


def _block(heading: str) -> list[str]:
    text = README.read_text(encoding="utf-8")
    block = text[text.index(heading) :].split("```", 2)[1]
    return [line.split("  #", 1)[0].strip() for line in block.strip().splitlines()]


def test_own_touch_bag_in_three_commands(tmp_path):
    """The README's three commands, on the bag `python -m pipeline.datagen.touch_bag` writes, as a user types
    them."""
    commands = _block("### Your own Touch bag in three commands")
    assert len(commands) == 3

    def run(command: str) -> subprocess.CompletedProcess:
        args = shlex.split(command)
        assert args[0] == "python"
        return subprocess.run(
            [sys.executable, *args[1:]], cwd=tmp_path, env=env(), capture_output=True, text=True, timeout=600
        )

    made = run("python -m pipeline.datagen.touch_bag recordings/touch_session")
    assert made.returncode == 0, made.stderr
    first, second, third = (run(c) for c in commands)
    assert first.returncode == 0, first.stderr
    assert "omni_msgs/msg/OmniButtonEvent" in first.stdout and "has no field 'data'" in first.stdout
    assert re.search(
        r"/phantom/pose\s+geometry_msgs/msg/PoseStamped\s+\d+\s+[\d.]+\s+-1699999187\.5", first.stdout
    )
    assert second.returncode == 0, second.stderr
    assert "demonstrations (button): 3" in second.stdout
    assert (tmp_path / "inspect" / "touch_session.png").exists()
    assert third.returncode == 0, third.stderr[-3000:]
    (run_dir,) = (tmp_path / "runs" / "own").iterdir()
    scores = (run_dir / "scores.csv").read_text()
    assert (run_dir / "report.md").exists()
    # executed about its own goal (sim.anchor=goal): on the writing plane, inside the envelope
    nn = {
        m: float(v)
        for _, case, method, m, v in (r.split(",") for r in scores.splitlines()[1:])
        if case == "touch_session" and method == "incremental_nn"
    }
    assert nn["envelope_violations"] == 0 and nn["rmse_m"] < 5e-4 and nn["completed"] == 1
