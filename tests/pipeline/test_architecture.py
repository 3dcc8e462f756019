"""The shape of the code, as docs/architecture.md states it: no import circle anywhere, no stage
importing another, (almost) no function-local imports of the project's own modules, a pipeline root of
the entry, the application and the registry, no module named like the standard library's or its own
package, no module far past the ~500-line guideline, ``dvc.yaml`` derived from the stage registry.  The
layers themselves are import-linter contracts (``pyproject.toml``, ``make lint``)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import grimp
import pytest

from tests.conftest import PY, REPO, env

PACKAGES = ("idmp", "pipeline")
#: Modules are split by concept, with ~500 lines as a guideline (a module a little past it stays whole);
#: one past this bound holds more than one concept.
MAX_LINES = 700
#: The pipeline's root: the entry, the application and the registry; everything else lives in a package.
ROOT_MODULES = {"__init__.py", "__main__.py", "app.py", "registry.py"}
#: Function-local imports of the project's own modules that are there on purpose: (file, module).
LOCAL_IMPORTS_ALLOWED: set[tuple[str, str]] = {
    # a parallel launcher's process only dispatches variants: the application is its workers' import
    ("pipeline/__main__.py", "pipeline"),
}


def _sources() -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (REPO / pkg).rglob("*.py"))


def _cycle(graph: grimp.ImportGraph) -> list[str] | None:
    """One import cycle of the graph (a list of modules, first == last), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for n in sorted(graph.find_modules_directly_imported_by(m)):
            if state.get(n) == 1:
                return path[path.index(n) :] + [n]
            if n not in state and (found := visit(n)):
                return found
        path.pop()
        state[m] = 2
        return None

    for m in sorted(graph.modules):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_import_circle_in_idmp_or_pipeline() -> None:
    graph = grimp.build_graph(*PACKAGES)
    assert _cycle(graph) is None, " -> ".join(_cycle(graph) or [])


def test_the_cycle_finder_finds_a_cycle() -> None:
    graph = grimp.ImportGraph()
    for a, b in (("x.a", "x.b"), ("x.b", "x.c"), ("x.c", "x.a"), ("x.c", "x.d")):
        graph.add_import(importer=a, imported=b)
    assert _cycle(graph) == ["x.a", "x.b", "x.c", "x.a"]


def test_no_stage_imports_another() -> None:
    """No module of a stage (its module, or its package and the helpers inside it) imports another's."""
    from pipeline import registry

    graph = grimp.build_graph(*PACKAGES)
    modules = {
        s.name: {s.module.__name__} | graph.find_descendants(s.module.__name__) for s in registry.STAGES
    }
    assert len(modules) == 7 and "pipeline.stages.simulate.rerun_tab" in modules["simulate"]
    for name, own in modules.items():
        others = set().union(*(m for other, m in modules.items() if other != name))
        for module in own:
            assert not (graph.find_modules_directly_imported_by(module) & others), module


def _local_project_imports(path: Path, root: Path = REPO) -> list[tuple[str, str]]:
    found = []
    for fn in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for node in ast.walk(fn):
                names = []
                if isinstance(node, ast.Import):
                    names = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom):
                    names = ["." if node.level else node.module or ""]
                found += [
                    (str(path.relative_to(root)), n) for n in names if n == "." or n.split(".")[0] in PACKAGES
                ]
    return found


def test_function_local_imports_of_the_project_are_the_listed_ones() -> None:
    local = {item for path in _sources() for item in _local_project_imports(path)}
    assert local <= LOCAL_IMPORTS_ALLOWED, sorted(local - LOCAL_IMPORTS_ALLOWED)


def test_the_local_import_scan_sees_one(tmp_path: Path) -> None:
    f = tmp_path / "probe.py"
    f.write_text("import os\n\n\ndef f():\n    from pipeline import artifacts\n    import numpy\n")
    assert _local_project_imports(f, tmp_path) == [("probe.py", "pipeline")]


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(REPO)))
def test_no_module_far_past_the_line_guideline(path: Path) -> None:
    assert len(path.read_text(encoding="utf-8").splitlines()) <= MAX_LINES


def test_the_pipeline_root_holds_the_entry_the_application_and_the_registry() -> None:
    root = {p.name for p in (REPO / "pipeline").glob("*.py")}
    assert root == ROOT_MODULES
    assert len(root - {"__init__.py"}) <= 5


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(REPO)))
def test_no_module_is_named_like_the_standard_library_or_its_own_package(path: Path) -> None:
    """``pipeline/inspect.py`` shadowed the standard library's ``inspect`` for every module beside it;
    ``pipeline/sim/sim.py`` would read as its package twice."""
    name = path.parent.name if path.stem == "__init__" else path.stem
    if path.stem in ("__init__", "__main__"):
        return
    assert name not in sys.stdlib_module_names, f"{path} is named like the standard library's {name}"
    assert name != path.parent.name, f"{path} is named like its own package"


def test_dvc_yaml_is_the_registry_written_out() -> None:
    proc = subprocess.run(
        [PY, "-m", "pipeline.tools.dvc_stages", "--check"],
        cwd=REPO,
        env=env(),
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
