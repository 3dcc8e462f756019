"""Stage keys include the code: after a change to a stage's code its old artifacts are out of date.

Unit tests of :mod:`pipeline.runtime.code_digest` on a tiny fake package, of
:func:`pipeline.runtime.rundir.stage_keys`
and :class:`pipeline.runtime.rundir.RunDir` with specs whose modules are in it; and end-to-end runs of
``python -m pipeline`` in a copy of the project whose align stage is then edited.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from pipeline.runtime import code_digest as cd
from pipeline.runtime import rundir
from pipeline.runtime.rundir import MissingInputError, RunDir, StageSpec
from tests.conftest import REPO

OUT_OF_DATE = "missing or out of date (config or code changed)"

# A tiny project package: every kind of import the analysis follows, and files it must leave out.
FAKE = {
    "__init__.py": "",
    "first.py": (
        "import json\n"  # not a project module: ignored
        "from . import helpers\n"  # relative, and a submodule imported by name
        "\n"
        "def run():\n"
        "    from fakepkg.lazy import thing  # inside a function\n"
        "    return thing\n"
        "\n"
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:  # for annotations only: never run, so not part of the code\n"
        "    from fakepkg import unused\n"
    ),
    "helpers.py": "from .sub.deep import VALUE\n",
    "lazy.py": "import fakepkg.sub\nthing = 1\n",
    "second.py": "import numpy as np\nfrom fakepkg.sub import model_path\n",
    "sub/__init__.py": "from pathlib import Path\nmodel_path = Path(__file__).with_name('model.urdf')\n",
    "sub/deep.py": "from ..level2 import X as VALUE\n",  # two levels up
    "sub/model.urdf": "<robot name='fake'/>\n",  # data next to a module of the closure
    "level2.py": "X = 2\n",
    "unused.py": "Y = 3\n",  # imported by no one
    "other/__init__.py": "",
    "other/table.yaml": "a: 1\n",  # data of a package outside the closure
    ".hidden": "",
    "__pycache__/first.cpython-311.pyc": "",
}


def _fake_package(root: Path, edits: dict[str, str] | None = None) -> Path:
    """Write ``root/fakepkg`` from :data:`FAKE`, with ``edits`` appended to some files; return its path."""
    pkg = root / "fakepkg"
    for name, text in FAKE.items():
        path = pkg / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text + (edits or {}).get(name, ""))
    return pkg


def _relative(files: list[Path], pkg: Path) -> set[str]:
    return {f.relative_to(pkg).as_posix() for f in files}


def test_module_files_follows_every_import_and_takes_the_data_files(tmp_path: Path) -> None:
    pkg = _fake_package(tmp_path)
    closure = {
        "__init__.py",
        "first.py",
        "helpers.py",
        "lazy.py",
        "sub/__init__.py",
        "sub/deep.py",
        "sub/model.urdf",
        "level2.py",
    }
    assert _relative(cd.module_files("fakepkg.first", roots=[pkg]), pkg) == closure
    assert _relative(cd.module_files("fakepkg.second", roots=[pkg]), pkg) == {
        "__init__.py",
        "second.py",
        "sub/__init__.py",
        "sub/model.urdf",  # sub's __init__ is not sub.deep
    }
    with pytest.raises(ModuleNotFoundError):
        cd.module_files("fakepkg.nonexistent", roots=[pkg])


def test_code_digest_changes_with_the_closure_only(tmp_path: Path) -> None:
    """Copies in distinct directories (so the per-process cache does not hide the edits)."""

    def digest(name: str, edits: dict[str, str] | None = None) -> str:
        return cd.code_digest("fakepkg.first", roots=[_fake_package(tmp_path / name, edits)])

    same = digest("same")
    assert len(same) == 16 and same == digest("same-elsewhere")  # paths enter relative to the root
    assert digest("unused-edited", {"unused.py": "Z = 4\n"}) == same
    assert digest("other-data-edited", {"other/table.yaml": "b: 2\n"}) == same
    assert digest("lazy-edited", {"lazy.py": "CHANGED = True\n"}) != same
    assert digest("deep-edited", {"level2.py": "CHANGED = True\n"}) != same
    assert digest("urdf-edited", {"sub/model.urdf": "<!-- heavier link -->\n"}) != same


def test_the_project_stages_closures_hold_their_imports() -> None:
    files = {p.relative_to(REPO).as_posix() for p in cd.module_files("pipeline.stages.simulate")}
    assert {"pipeline/stages/simulate/__init__.py", "pipeline/sim/phantom.urdf"} <= files  # and its arm
    assert any(f.startswith("idmp/control/") for f in files)  # the controllers it runs
    assert all(not f.startswith("tests/") and "__pycache__" not in f for f in files)


SPECS = [
    StageSpec("first", (), ("x",), module="fakepkg.first"),
    StageSpec("second", ("first",), ("y",), module="fakepkg.second"),
    StageSpec("plain", (), ("x",)),  # no module: a key of the config only, as before
]
CFG = OmegaConf.create({"x": {"a": 1}, "y": {"b": 2}})


def _keys(monkeypatch: pytest.MonkeyPatch, root: Path) -> dict[str, str]:
    """``stage_keys`` with ``root/fakepkg`` as the (only) project package, found on sys.path."""
    with monkeypatch.context() as m:
        m.setattr(cd, "PROJECT_PACKAGES", ("fakepkg",))
        m.syspath_prepend(str(root))
        assert cd.project_roots() == ((root / "fakepkg").resolve(),)
        return rundir.stage_keys(CFG, SPECS)


def test_stage_keys_include_the_code_and_chain_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _fake_package(tmp_path / "a")
    _fake_package(tmp_path / "a2")
    _fake_package(tmp_path / "b", {"helpers.py": "EXTRA = 1\n"})  # only in first's closure
    _fake_package(tmp_path / "c", {"second.py": "EXTRA = 1\n"})  # only in second's
    base = _keys(monkeypatch, tmp_path / "a")
    assert _keys(monkeypatch, tmp_path / "a2") == base  # the same code: the same keys
    first_edited = _keys(monkeypatch, tmp_path / "b")
    assert first_edited["first"] != base["first"]
    assert first_edited["second"] != base["second"]  # through `needs`
    assert first_edited["plain"] == base["plain"]
    second_edited = _keys(monkeypatch, tmp_path / "c")
    assert second_edited["first"] == base["first"] and second_edited["second"] != base["second"]
    # Without a module the key is what it was before code entered it: old run directories stay valid.
    assert base["plain"] == rundir.stage_keys(CFG, [StageSpec("plain", (), ("x",))])["plain"]


def test_run_dir_refuses_and_does_not_adopt_artifacts_of_other_code(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _fake_package(tmp_path / "old")
    _fake_package(tmp_path / "new", {"first.py": "EXTRA = 1\n"})
    old_keys, new_keys = _keys(monkeypatch, tmp_path / "old"), _keys(monkeypatch, tmp_path / "new")
    runs = tmp_path / "runs"
    with monkeypatch.context() as m:
        m.setattr(cd, "PROJECT_PACKAGES", ("fakepkg",))
        m.syspath_prepend(str(tmp_path / "old"))
        old = RunDir(runs / "old", SPECS, old_keys)
        old.begin("first")
        old.finish("first", 0.0, [])
        mark = json.loads((old.stage_dir("first") / rundir.DONE).read_text())
        assert mark["key"] == old_keys["first"]
        assert mark["code"] == cd.code_digest("fakepkg.first")
    assert RunDir(runs / "same", SPECS, old_keys).ensure_inputs("second", [runs]) == [("first", runs / "old")]
    new = RunDir(runs / "new", SPECS, new_keys)
    with pytest.raises(MissingInputError, match=re.escape(OUT_OF_DATE)):
        new.ensure_inputs("second", [runs])
    assert not new.stage_dir("first").exists()


def test_a_file_beside_the_run_directories_is_no_candidate(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A log file among the siblings (``run_dir=/tmp/x`` searches /tmp) is skipped when looking for
    artifacts to adopt, not a NotADirectoryError; a complete sibling after it is still found."""
    _fake_package(tmp_path / "pkg")
    keys = _keys(monkeypatch, tmp_path / "pkg")
    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / "a.log").write_text("not a run directory\n")
    with pytest.raises(MissingInputError):
        RunDir(runs / "new", SPECS, keys).ensure_inputs("second", [runs])
    with monkeypatch.context() as m:
        m.setattr(cd, "PROJECT_PACKAGES", ("fakepkg",))
        m.syspath_prepend(str(tmp_path / "pkg"))
        done = RunDir(runs / "b_done", SPECS, keys)
        done.begin("first")
        done.finish("first", 0.0, [])
    assert RunDir(runs / "new", SPECS, keys).ensure_inputs("second", [runs]) == [("first", runs / "b_done")]


# --- end to end: python -m pipeline in a copy of the project -------------------------------------------

COPIED = ("pipeline", "idmp", "conf", "hydra_plugins")
DATA = "data/lasa/Angle.mcap"
SMALL = [
    f"data.files=[{DATA}]",
    "data.demos=[0,1]",
    "align.n_samples=200",
    "dmp.n_kernels=10",
    "record=false",
    "progress=false",
]


class Copy:
    """A copy of the project's packages, config and one demonstration log, run as a user runs it."""

    def __init__(self, root: Path) -> None:
        self.root = root
        for name in COPIED:
            shutil.copytree(REPO / name, root / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        (root / DATA).parent.mkdir(parents=True)
        shutil.copy2(REPO / DATA, root / DATA)
        self.runs = root / "runs"
        self.env = {**os.environ, "PYTHONPATH": str(root), "DVC_NO_ANALYTICS": "1", "MPLBACKEND": "Agg"}

    def python(self, *args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, *args], cwd=self.root, env=self.env, capture_output=True, text=True, timeout=600
        )

    def __call__(self, *overrides: str, status: int = 0) -> subprocess.CompletedProcess[str]:
        proc = self.python("-m", "pipeline", *SMALL, f"run_root={self.runs}", *overrides)
        assert proc.returncode == status, f"{overrides}: exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
        return proc

    def run_dir(self, override: str = "") -> Path:
        """The one run directory made with ``override``, or, without one, the one made with no ``idmp.*``.

        (Found by Hydra's record of the overrides: a long variant name is shortened to a hash.)
        """
        dirs = {d: (d / ".hydra" / "overrides.yaml").read_text() for d in (self.runs / "quick").iterdir()}
        found = [d for d, text in dirs.items() if (override in text if override else "idmp." not in text)]
        assert len(found) == 1, (override, dirs)
        return found[0]

    def edit_align(self) -> None:
        """A harmless change to the align stage's source, as a developer's edit would be."""
        with open(self.root / "pipeline" / "stages" / "align.py", "a") as f:
            f.write("\n_CODE_EDITED_BY_TEST_CACHE = True\n")


def _state(stage_dir: Path) -> dict[str, tuple[int, int]]:
    """Inode and modification time of every file: they change when a stage rewrites its outputs."""
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in sorted(stage_dir.iterdir())}


def _marker(stage_dir: Path) -> dict:
    return json.loads((stage_dir / rundir.DONE).read_text())


PROBE = "import pipeline, {0} as r; print(pipeline.__file__, all(spec.module for spec in r.specs()))"


@pytest.fixture
def project(tmp_path: Path) -> Copy:
    copy = Copy(tmp_path / "project")
    # Whichever module holds the registry (pipeline.registry; formerly pipeline.stages).
    registry = "pipeline.registry" if (copy.root / "pipeline" / "registry.py").exists() else "pipeline.stages"
    probe = copy.python("-c", PROBE.format(registry))
    assert probe.returncode == 0, probe.stderr
    where, modules = probe.stdout.split()
    assert Path(where).resolve() == (copy.root / "pipeline" / "__init__.py").resolve()  # the copy, not REPO
    assert modules == "True", (
        "the registry builds StageSpec without module=..., so no stage key covers the code: "
        'give each StageSpec module=f"pipeline.stages.{name}"'
    )
    return copy


@pytest.mark.slow
def test_edited_stage_code_makes_its_artifacts_out_of_date(project: Copy) -> None:
    project("stage=[ingest,align]")
    rd = project.run_dir()
    align_mark, align_files = _marker(rd / "align"), _state(rd / "align")
    assert align_mark["code"]

    # The same code: fit_dmp reads the artifacts in place, nothing before it is recomputed.
    project("stage=fit_dmp")
    assert _marker(rd / "align") == align_mark and _state(rd / "align") == align_files
    fit_mark = _marker(rd / "fit_dmp")

    project.edit_align()
    # (a) refused, with the reason, rather than fitting on stale aligned demonstrations
    refused = project("stage=fit_dmp", status=2)
    assert OUT_OF_DATE in refused.stderr
    assert _marker(rd / "align") == align_mark and _state(rd / "align") == align_files

    # (b) running what the message asks for recomputes align (and all that depends on the edited code)
    asked = re.search(r"'stage=\[([a-z_,]+)\]'", refused.stderr)
    assert asked, refused.stderr
    rerun = asked.group(1).split(",")
    assert "align" in rerun
    project(f"stage=[{','.join([*rerun, 'fit_dmp'])}]")
    new_align = _marker(rd / "align")
    assert new_align["key"] != align_mark["key"] and new_align["code"] != align_mark["code"]
    assert new_align["finished_unix"] > align_mark["finished_unix"]
    assert set(_state(rd / "align")) == set(align_files)
    assert all(_state(rd / "align")[f] != align_files[f] for f in align_files)  # every file rewritten
    assert _marker(rd / "fit_dmp")["key"] != fit_mark["key"]  # the key chains through `needs`
    assert _marker(rd / "fit_dmp")["needs"]["align"] == new_align["key"]


@pytest.mark.slow
def test_a_sibling_run_directorys_stale_artifacts_are_not_adopted(project: Copy) -> None:
    project("stage=[ingest,align]")
    first = project.run_dir()

    # The same code: a run directory of other idmp settings adopts ingest and align.
    project("stage=fit_dmp", "idmp.max_increments=3")
    sibling = project.run_dir("idmp.max_increments=3")
    assert sibling != first
    for stage in ("ingest", "align"):
        assert _marker(sibling / stage) == _marker(first / stage)

    project.edit_align()
    refused = project("stage=fit_dmp", "idmp.max_increments=4", status=2)
    assert OUT_OF_DATE in refused.stderr
    assert not (project.run_dir("idmp.max_increments=4") / "align").exists()
