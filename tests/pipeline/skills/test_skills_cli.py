"""``python -m pipeline.skills``, run the way a user types it: list, show, history, export, rm, and
the errors (one ``error:`` line on stderr, exit status 2, no traceback)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest
from numpy.testing import assert_array_equal

import idmp
from pipeline.skills.store import SkillStore
from tests.conftest import PY, env
from tests.pipeline.skills.test_skill_store import T, populated


def skills(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [PY, "-m", "pipeline.skills", *args], cwd=cwd, env=env(), capture_output=True, text=True, timeout=120
    )


@pytest.fixture(scope="module")
def store_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A working directory whose ``skills/`` holds sine v1 (DMP), v2 and v3 (IDMP, networks, scores)."""
    cwd = tmp_path_factory.mktemp("cli")
    populated(cwd / "skills", cwd)
    return cwd


def _fails(proc: subprocess.CompletedProcess, *words: str) -> None:
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("error: ") and "Traceback" not in proc.stderr, proc.stderr
    for word in words:
        assert word in proc.stderr, proc.stderr


def test_list_shows_each_skill_with_its_latest_version_and_count(store_dir: Path) -> None:
    proc = skills(store_dir, "list")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "store skills: 1 skill"
    assert lines[1].split() == ["name", "latest", "versions", "removed"]
    assert lines[2].split() == ["sine", "v3", "3", "0"]


def test_list_of_an_empty_store_and_an_unfinished_save(tmp_path: Path) -> None:
    assert skills(tmp_path, "list").stdout == "store skills: no skills\n"
    SkillStore(tmp_path / "skills").save(
        "s", model=idmp.DMP(4).fit(T, T[:, None] ** 2), lineage={}, parent=None
    )
    (tmp_path / "skills" / "s" / ".tmp-crashed").mkdir()
    proc = skills(tmp_path, "--store", str(tmp_path / "skills"), "list")
    assert proc.stdout.splitlines()[2].split() == ["s", "v1", "1", "0"]
    assert "note: s has 1 unfinished save(s) (.tmp-crashed)" in proc.stdout


def test_show_prints_the_lineage_files_and_sizes(store_dir: Path) -> None:
    proc = skills(store_dir, "show", "sine@v2")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert out.startswith("sine@v2  skills/sine/v2\nparent: v1  commit: ")
    size = (store_dir / "skills" / "sine" / "v2" / "model.npz").stat().st_size
    assert f"model.npz      {size:>12,} B  sha256 " in out and "network.npz" in out and "scores.csv" in out
    lineage = json.loads(out.split("lineage:\n", 1)[1])
    assert lineage["parent"] == 1 and lineage["version"] == 2 and lineage["demos"][0]["case"] == "session"
    assert skills(store_dir, "show", "sine").stdout.startswith("sine@v3 ")


def test_history_prints_the_table_and_writes_the_figure(store_dir: Path, tmp_path: Path) -> None:
    proc = skills(store_dir, "history", "sine")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].split() == [
        "version", "parent", "created", "commit", "kind", "kernels", "increments", "logs", "demos",
        "centres", "first_s_mm", "rmse_mm",
    ]  # fmt: skip
    assert [line.split()[0] for line in lines[1:4]] == ["v1", "v2", "v3"]
    assert lines[3].split()[4:7] == ["IDMP", "6", "5"]
    assert lines[0].index("kind") == lines[1].index("DMP")  # aligned columns
    assert lines[-1] == "wrote figure: sine_history.png"
    assert (store_dir / "sine_history.png").read_bytes()[:4] == b"\x89PNG"
    figure = tmp_path / "fig" / "h.png"
    proc = skills(store_dir, "history", "sine", "--figure", str(figure))
    assert proc.stdout.splitlines()[-1] == f"wrote figure: {figure}" and figure.exists()


def test_export_then_load_the_exported_model(store_dir: Path, tmp_path: Path) -> None:
    dest = tmp_path / "sine_v3"
    proc = skills(store_dir, "export", "sine@v3", str(dest))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"exported sine@v3 to {dest}: ")
    exported = idmp.load(dest / "model.npz")
    stored = SkillStore(store_dir / "skills").get("sine@v3").model()
    assert exported.n_increments_ == 5
    assert_array_equal(exported.rollout(T), stored.rollout(T))
    assert os.access(dest / "model.npz", os.R_OK)
    _fails(skills(store_dir, "export", "sine@v3", str(dest)), "not an empty directory")


def test_rm_needs_yes_and_numbers_stay_taken(tmp_path: Path) -> None:
    populated(tmp_path / "skills", tmp_path)
    _fails(skills(tmp_path, "rm", "sine@v2"), "rm would remove sine@v2 for good", "--yes")
    _fails(skills(tmp_path, "rm", "sine"), "sine@v1, sine@v2, sine@v3", "--yes")
    assert SkillStore(tmp_path / "skills").versions("sine") == [1, 2, 3]
    proc = skills(tmp_path, "rm", "sine@v2", "--yes")
    assert proc.returncode == 0 and proc.stdout == "removed sine@v2\n"
    assert skills(tmp_path, "list").stdout.splitlines()[2].split() == ["sine", "v3", "2", "1"]
    _fails(skills(tmp_path, "show", "sine@v2"), "sine@v2 was removed (", "): sine has v1, v3; removed: v2")
    _fails(skills(tmp_path, "rm", "sine@v2", "--yes"), "was removed")


def test_errors_are_one_line_and_exit_2(store_dir: Path) -> None:
    _fails(skills(store_dir, "show", "nope"), "no skill 'nope'", "it holds sine (v1, v2, v3)")
    _fails(skills(store_dir, "history", "nope"), "no skill 'nope'")
    _fails(skills(store_dir, "show", "sine@v9"), "sine@v9 does not exist: sine has v1, v2, v3")
    _fails(skills(store_dir, "show", "bad name@v0"), "bad skill reference 'bad name@v0'", "NAME@vK")
    _fails(skills(store_dir, "--store", "elsewhere", "show", "sine"), "elsewhere (no store there yet)")
    _fails(skills(store_dir, "history", "sine@v2"), "history takes a skill name")


def test_a_damaged_version_is_named(tmp_path: Path) -> None:
    populated(tmp_path / "skills", tmp_path)
    model = tmp_path / "skills" / "sine" / "v2" / "model.npz"
    model.chmod(0o644)
    data = bytearray(model.read_bytes())
    data[100] ^= 0xFF
    model.write_bytes(bytes(data))
    _fails(skills(tmp_path, "show", "sine@v2"), "sine@v2 is damaged", "model.npz differs from its manifest")
    _fails(skills(tmp_path, "history", "sine"), "sine@v2 is damaged", "model.npz")
    assert skills(tmp_path, "show", "sine@v3").returncode == 0
