"""The console scripts of ``[project.scripts]``: installed as declared, and each prints its ``--help``."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from importlib.metadata import distribution
from pathlib import Path

import pytest

PYPROJECT = Path(__file__).resolve().parents[2] / "pyproject.toml"
SCRIPTS: dict[str, str] = tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))["project"]["scripts"]
BIN = Path(sys.executable).parent  # the venv running the tests: where pip installed the scripts


def test_every_declared_script_is_installed_with_its_target():
    installed = {
        ep.name: ep.value for ep in distribution("idmp").entry_points if ep.group == "console_scripts"
    }
    assert installed == SCRIPTS, "out of date: pip install -e . --no-deps"


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_script_prints_its_help(script: str):
    done = subprocess.run([str(BIN / script), "--help"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    # argparse's "usage: idmp-compare ..." and, for the Hydra app, the header of its help
    assert f"usage: {script}" in done.stdout, done.stdout


@pytest.mark.parametrize("script", sorted(set(SCRIPTS) - {"idmp-run"}))
def test_a_wrong_option_is_one_usage_error_not_a_traceback(script: str):
    done = subprocess.run(
        [str(BIN / script), "--no-such-option"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2
    assert f"usage: {script}" in done.stderr and f"{script}: error: " in done.stderr, done.stderr
    assert "Traceback" not in done.stderr


def test_the_hydra_app_refuses_an_unknown_key_in_one_message():
    done = subprocess.run(
        [str(BIN / "idmp-run"), "no_such_key=1"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 1
    assert "Key 'no_such_key' not in 'Config'" in done.stderr and "Traceback" not in done.stderr
