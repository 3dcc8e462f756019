"""Digests of a module's code, for the stage keys of :mod:`pipeline.runtime.rundir`.

The code of a stage is the source of its module and of every project module it imports, directly or
not, found by reading the sources (:mod:`ast`), not by importing them.  Imports inside functions count
too (the stages import the heavy parts of the library lazily), and importing ``a.b.c`` counts as
importing the packages ``a`` and ``a.b`` as well, since Python runs their ``__init__.py``.  Imports
under ``if TYPE_CHECKING:`` do not: they name types for annotations and never run (a stage annotates
with the config schema's dataclasses, whose code is not the stage's).  Data files
next to those modules (``pipeline/sim/phantom.urdf``, say) are part of the code: the simulator reads them.

Only the project packages (:data:`PROJECT_PACKAGES`) are followed; third-party libraries are not.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
from collections.abc import Iterable, Iterator, Sequence
from functools import cache
from pathlib import Path

#: Top-level packages whose modules are the project's code.
PROJECT_PACKAGES = ("idmp", "pipeline")
#: Files in a module's directory that are neither code nor data.
_NOT_DATA = (".py", ".pyc", ".pyo", "~")


def project_roots() -> tuple[Path, ...]:
    """Directories of the :data:`PROJECT_PACKAGES` that ``import`` would load (not importing them).

    Returns
    -------
    tuple of Path
        One directory per package that can be found, e.g. ``Path(pipeline.__file__).parent``.
    """
    roots = []
    for name in PROJECT_PACKAGES:
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.submodule_search_locations:
            roots.append(Path(next(iter(spec.submodule_search_locations))).resolve())
    return tuple(roots)


def module_files(module: str, roots: Sequence[Path] | None = None) -> list[Path]:
    """The files that make up ``module``: its source, the project modules it imports, their data files.

    Parameters
    ----------
    module : str
        Dotted name of a project module, e.g. ``"pipeline.stages.align"``.
    roots : sequence of Path, optional
        Directories of the top-level packages to follow (each package is named after its directory);
        by default :func:`project_roots`.

    Returns
    -------
    list of Path
        Sorted absolute paths: the ``.py`` files of the import closure (packages as their
        ``__init__.py``), and every other regular, non-hidden file in the directory of one of them.

    Raises
    ------
    ModuleNotFoundError
        If ``module`` is not a module of one of the ``roots``.
    """
    packages = {r.name: r for r in (Path(p).resolve() for p in (project_roots() if roots is None else roots))}
    if _source(module, packages) is None:
        raise ModuleNotFoundError(f"{module!r} is not a module of the packages {sorted(packages)}")
    seen: dict[str, Path] = {}
    todo = [module]
    while todo:
        name = todo.pop()
        for full in _with_parents(name):
            path = _source(full, packages)
            if path is not None and full not in seen:
                seen[full] = path
                todo.extend(_imports(full, path, path.stat().st_mtime_ns))
    files = set(seen.values())
    for folder in {p.parent for p in seen.values()}:
        files.update(f for f in folder.iterdir() if f.is_file() and _is_data(f.name))
    return sorted(files)


def code_digest(module: str, roots: Sequence[Path] | None = None) -> str:
    """Hash of the files of :func:`module_files`; it changes when any of them does.

    Computed once per process for a module and set of roots: the code does not change under a run.

    Parameters
    ----------
    module : str
        Dotted name of a project module, e.g. ``"pipeline.stages.align"``.
    roots : sequence of Path, optional
        As in :func:`module_files`.

    Returns
    -------
    str
        The first 16 hex digits of a sha256 over the files' paths (relative to the roots' parent) and bytes.
    """
    return _digest(module, tuple(Path(r).resolve() for r in (project_roots() if roots is None else roots)))


@cache  # functools.lru_cache without a size limit
def _digest(module: str, roots: tuple[Path, ...]) -> str:
    h = hashlib.sha256()
    for path in module_files(module, roots):
        base = next(r.parent for r in roots if path.is_relative_to(r))
        data = path.read_bytes()
        h.update(f"{path.relative_to(base).as_posix()}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()[:16]


def _is_data(name: str) -> bool:
    return not name.startswith(".") and not name.endswith(_NOT_DATA)


def _with_parents(name: str) -> list[str]:
    """``a.b.c`` -> ``a``, ``a.b``, ``a.b.c``: importing a module runs its packages' ``__init__.py``."""
    parts = name.split(".")
    return [".".join(parts[: i + 1]) for i in range(len(parts))]


def _source(name: str, packages: dict[str, Path]) -> Path | None:
    """The file of project module ``name`` (a package's ``__init__.py``), or None if it is not one."""
    top, *rest = name.split(".")
    if top not in packages:
        return None
    base = packages[top].joinpath(*rest)
    for candidate in (base / "__init__.py", base.with_suffix(".py") if rest else None):
        if candidate is not None and candidate.is_file():
            return candidate
    return None


@cache  # every stage's closure holds much the same files: parse each once (per version on disk)
def _imports(name: str, path: Path, mtime_ns: int) -> tuple[str, ...]:
    """Every module name ``import`` and ``from ... import`` statements anywhere in ``path`` may load."""
    return tuple(_imported_names(name, path))


def _run_nodes(tree: ast.AST) -> Iterator[ast.AST]:
    """Every node of ``tree`` (as :func:`ast.walk`) but those in the body of ``if TYPE_CHECKING:``."""
    todo = [tree]
    while todo:
        node = todo.pop()
        yield node
        test = node.test if isinstance(node, ast.If) else None
        if getattr(test, "id", getattr(test, "attr", None)) == "TYPE_CHECKING":
            todo.extend(node.orelse)
        else:
            todo.extend(ast.iter_child_nodes(node))


def _imported_names(name: str, path: Path) -> Iterable[str]:
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in _run_nodes(ast.parse(path.read_bytes(), filename=str(path))):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                up = parts[: len(parts) - node.level + 1] if node.level <= len(parts) else []
                if not up:
                    continue  # beyond the top-level package: not importable
                base = ".".join(up + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            yield base
            # `from pkg import name` loads the submodule pkg.name when there is one.
            yield from (f"{base}.{alias.name}" for alias in node.names if alias.name != "*")


__all__ = ["PROJECT_PACKAGES", "code_digest", "module_files", "project_roots"]
