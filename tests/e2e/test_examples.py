"""Every ``examples/*.py`` runs as a user runs it and writes its figure (a new one is tested as it lands)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))
#: Those that take more than ~10 s (the simulated arm: pybullet and the compiled loop's start-up).
SLOW = {"plot_simulated_arm.py"}


def test_there_are_examples():
    assert len(SCRIPTS) >= 5, SCRIPTS


@pytest.mark.parametrize(
    "script",
    [pytest.param(s, id=s.stem, marks=[pytest.mark.slow] if s.name in SLOW else []) for s in SCRIPTS],
)
def test_example_runs_and_writes_its_figure(script: Path, tmp_path: Path):
    done = subprocess.run(
        [sys.executable, str(script), str(tmp_path)], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    figures = list(tmp_path.glob("*.png"))
    assert [f.name for f in figures] == [f"{script.stem}.png"]
    assert figures[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figures[0].stat().st_size > 10_000
    assert done.stdout.strip(), "an example prints its key numbers"
