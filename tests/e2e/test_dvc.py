"""DVC end to end in a throw-away copy of the repository: ``dvc repro`` builds every stage from
params.yaml, and ``dvc exp run -S idmp.max_increments=2`` recomposes conf/ (Hydra composition, schema
found through hydra_plugins/) and the new value reaches the code and the metrics."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import REPO, env

pytestmark = pytest.mark.slow

#: The committed files a fresh clone has; `.dvc/config` enables DVC's Hydra composition.
COPY = [
    ".dvc",
    "conf",
    "pipeline",
    "idmp",
    "hydra_plugins",
    "data",
    "dvc.yaml",
    "params.yaml",
    ".dvcignore",
    ".gitignore",
    "pyproject.toml",
]


def _run(cmd: list[str], cwd: Path, e: dict[str, str]) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, cwd=cwd, env=e, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{' '.join(cmd)}:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


@pytest.fixture
def dvc_repo(tmp_path: Path) -> tuple[Path, dict[str, str]]:
    dvc = shutil.which("dvc") or str(Path(sys.executable).parent / "dvc")
    if not Path(dvc).exists():
        pytest.skip("dvc is not installed (extra `dev`)")
    repo = tmp_path / "repo"
    repo.mkdir()
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "tmp", "cache")
    for name in COPY:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, repo / name, ignore=ignore)
        elif src.exists():
            shutil.copy2(src, repo / name)
    e = env()
    e["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), e.get("PATH", "")])
    e["PYTHONPATH"] = str(repo)  # the copy's code, for the stages and for DVC's Hydra plugin scan
    e.update(GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@t", GIT_COMMITTER_NAME="t", GIT_COMMITTER_EMAIL="t@t")
    _run(["git", "init", "-q"], repo, e)
    assert "enabled = true" in (repo / ".dvc" / "config").read_text()
    _run(["git", "add", "-A"], repo, e)
    _run(["git", "commit", "-qm", "copy"], repo, e)
    return repo, e


def test_repro_then_exp_run_reaches_the_code(dvc_repo: tuple[Path, dict[str, str]]) -> None:
    repo, e = dvc_repo
    dvc = shutil.which("dvc", path=e["PATH"])
    _run([dvc, "repro"], repo, e)
    metrics = json.loads((repo / "runs/dvc/metrics.json").read_text())
    default = yaml.safe_load((repo / "params.yaml").read_text())["idmp"]["max_increments"]
    assert metrics["idmp/increments"] == default
    assert (repo / "dvc.lock").exists()

    _run([dvc, "exp", "run", "-S", "idmp.max_increments=2"], repo, e)
    params = yaml.safe_load((repo / "params.yaml").read_text())
    assert params["idmp"]["max_increments"] == 2  # DVC recomposed conf/ with the override
    metrics = json.loads((repo / "runs/dvc/metrics.json").read_text())
    assert metrics["idmp/increments"] == 2  # ... and the stages read it
    shown = _run([dvc, "exp", "show", "--json"], repo, e).stdout
    assert "max_increments" in shown
