"""One version of a stored skill on disk: its files, its manifest, how it is verified and written.

A version directory holds::

    model.npz       the skill, read by idmp.load (DMP, DMP+, IDMP, multi-style IDMP, transition state)
    network.npz     optional: the controller's incremental network (IncrementalRBF.state())
    scores.csv      optional: the run's scores (experiment,case,method,metric,value)
    lineage.json    where the version came from (see :meth:`pipeline.skills.store.SkillStore.save`)
    manifest.json   FORMAT, name, version and the sha256 and size of every other file; written last
    removed.json    only in a removed version: a tombstone, whose other files are gone

Every file is fsynced and made read-only before the directory is published; :func:`read_version`
checks every one against the manifest and refuses any difference, naming the version and the file.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import idmp
from pipeline.contracts.scores import COLUMNS
from pipeline.runtime.errors import ConfigError, DataError

FORMAT = "pipeline.skills/1"
MODEL = "model.npz"
NETWORK = "network.npz"
SCORES = "scores.csv"
LINEAGE = "lineage.json"
MANIFEST = "manifest.json"
REMOVED = "removed.json"
#: The arrays of :meth:`idmp.control.IncrementalRBF.state`, which a network file must hold.
NETWORK_KEYS = ("centres", "widths", "weights", "add_radius", "n_original")

NAME_RE = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]*")
VERSION_DIR_RE = re.compile(r"v([1-9][0-9]*)")
REF_FORM = "NAME or NAME@vK (NAME of letters, digits, '_', '.' and '-', not starting with '.'; K >= 1)"
_REPO = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class SkillRef:
    """``NAME`` (``version`` None: the latest) or ``NAME@vK``."""

    name: str
    version: int | None = None

    def __str__(self) -> str:
        return self.name if self.version is None else f"{self.name}@v{self.version}"


def check_name(name: str) -> str:
    """``name`` if it may name a skill, else :class:`~pipeline.runtime.errors.ConfigError` saying the form."""
    if not isinstance(name, str) or not NAME_RE.fullmatch(name):
        raise ConfigError(f"bad skill name {name!r}: expected {REF_FORM}")
    return name


def parse_ref(text: str | SkillRef) -> SkillRef:
    """Read ``"obstacle"`` or ``"obstacle@v2"``.

    Parameters
    ----------
    text : str or SkillRef
        ``NAME`` or ``NAME@vK``; a :class:`SkillRef` is returned as it is.

    Returns
    -------
    SkillRef

    Raises
    ------
    pipeline.runtime.errors.ConfigError
        Naming ``text`` and the expected form: a name with other characters or a leading dot, a
        version that is not ``v`` and a number >= 1 without leading zeros.
    """
    if isinstance(text, SkillRef):
        return text
    name, at, version = str(text).partition("@")
    match = VERSION_DIR_RE.fullmatch(version)
    if not NAME_RE.fullmatch(name) or (at and not match):
        raise ConfigError(f"bad skill reference {text!r}: expected {REF_FORM}")
    return SkillRef(name, int(match.group(1)) if match else None)


def sha256(path: Path) -> str:
    """Hex sha256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def log_record(path: str | os.PathLike[str]) -> dict[str, str]:
    """``{"path", "sha256"}`` of a demonstration log, as ``lineage["logs"]`` holds them."""
    return {"path": os.fspath(path), "sha256": sha256(Path(path))}


def git_commit(repo: Path = _REPO) -> str:
    """``git rev-parse HEAD`` of ``repo``, or ``"unknown"`` (not a checkout, no git)."""
    try:
        proc = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True, timeout=10, check=True
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return proc.stdout.strip() or "unknown"


@dataclass(frozen=True)
class StoredVersion:
    """One verified version of a skill.

    Attributes
    ----------
    name, version : str, int
    directory : Path
    model_path : Path
    network_path, scores_path : Path or None
        None when the version has no such file.
    lineage : dict
        ``lineage.json``.
    files : dict
        The manifest's ``{file: {"sha256", "size"}}``.
    """

    name: str
    version: int
    directory: Path
    model_path: Path
    network_path: Path | None
    scores_path: Path | None
    lineage: dict[str, Any]
    files: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def ref(self) -> SkillRef:
        return SkillRef(self.name, self.version)

    @property
    def parent(self) -> int | None:
        return self.lineage.get("parent")

    def model(self) -> Any:
        """The skill, as :func:`idmp.load` reads it (the kind that was saved)."""
        try:
            return idmp.load(self.model_path)
        except ValueError as err:
            raise DataError(f"{self.ref}: {err}") from None

    def network(self) -> dict[str, np.ndarray] | None:
        """The network's arrays (:meth:`idmp.control.IncrementalRBF.from_state` takes them), or None."""
        if self.network_path is None:
            return None
        with np.load(self.network_path, allow_pickle=False) as npz:
            return {k: npz[k] for k in npz.files}


def read_version(directory: Path, name: str | None = None, version: int | None = None) -> StoredVersion:
    """Verify a version directory (in a store, or one :meth:`SkillStore.export` wrote) and describe it.

    Parameters
    ----------
    directory : Path
    name, version : optional
        What the directory must hold (its place in a store); None accepts what its manifest says.

    Raises
    ------
    pipeline.runtime.errors.DataError
        Naming the version and the file: a missing or unreadable manifest, a file it lists that is
        missing or differs (size, sha256), a file it does not list, a manifest of another version.
    """
    directory = Path(directory)
    label = f"{name}@v{version}" if name is not None else str(directory)
    damaged = f"{label} is damaged ({directory})"
    try:
        manifest = json.loads((directory / MANIFEST).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataError(f"{damaged}: {MANIFEST} is missing, so none of its files can be trusted") from None
    except (OSError, ValueError) as err:
        raise DataError(f"{damaged}: {MANIFEST} cannot be read ({err})") from None
    if not isinstance(manifest, dict):
        manifest = {}
    files = manifest.get("files")
    if manifest.get("format") != FORMAT or not isinstance(files, dict) or not {MODEL, LINEAGE} <= set(files):
        raise DataError(f"{damaged}: {MANIFEST} is not a {FORMAT} manifest listing {MODEL} and {LINEAGE}")
    said = f"{manifest.get('name')}@v{manifest.get('version')}"
    if (name is not None and manifest.get("name") != name) or (
        version is not None and manifest.get("version") != version
    ):
        raise DataError(f"{damaged}: {MANIFEST} says it is {said}, not {label} (moved by hand?)")
    for file, entry in files.items():
        path = directory / file
        if not isinstance(entry, dict) or Path(file).name != file or file.startswith("."):
            raise DataError(f"{damaged}: {MANIFEST} lists {file!r} wrongly")
        if not path.is_file():
            raise DataError(f"{damaged}: {file} is missing")
        if (size := path.stat().st_size) != entry.get("size"):
            raise DataError(f"{damaged}: {file} has {size} bytes, its manifest says {entry.get('size')}")
        if sha256(path) != entry.get("sha256"):
            raise DataError(f"{damaged}: {file} differs from its manifest (sha256)")
    extra = sorted(p.name for p in directory.iterdir() if p.name not in files and p.name != MANIFEST)
    if extra:
        raise DataError(f"{damaged}: it holds {', '.join(extra)}, which its manifest does not list")
    try:
        lineage = json.loads((directory / LINEAGE).read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise DataError(f"{damaged}: {LINEAGE} cannot be read ({err})") from None
    return StoredVersion(
        name=manifest["name"],
        version=manifest["version"],
        directory=directory,
        model_path=directory / MODEL,
        network_path=directory / NETWORK if NETWORK in files else None,
        scores_path=directory / SCORES if SCORES in files else None,
        lineage=lineage,
        files=files,
    )


def umask() -> int:
    """The process's umask (reading it means setting it: set it back at once)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _copy(what: str, source: str | os.PathLike[str], dest: Path) -> None:
    try:
        shutil.copyfile(source, dest)
    except OSError as err:
        raise DataError(f"{what} {os.fspath(source)}: cannot be read ({err.strerror or err})") from None


def put_model(model: Any, dest: Path) -> str:
    """Copy (or save) the model to ``dest`` and check that :func:`idmp.load` reads it."""
    if isinstance(model, (str, os.PathLike)):
        _copy("model", model, dest)
    elif hasattr(model, "save"):
        model.save(dest)
    else:
        raise ConfigError(
            f"model: expected a model file or a model with save(path), got {type(model).__name__}"
        )
    try:
        idmp.load(dest)
    except ValueError as err:
        source = model if isinstance(model, (str, os.PathLike)) else type(model).__name__
        raise DataError(f"model {source}: not a model idmp.load reads ({err})") from None
    return MODEL


def put_network(network: Any, dest: Path) -> str:
    """Copy (or write) the network to ``dest`` and check that it holds :data:`NETWORK_KEYS`."""
    if isinstance(network, Mapping):
        with open(dest, "xb") as f:
            np.savez(f, **{k: np.asarray(v) for k, v in network.items()})
    else:
        _copy("network", network, dest)
    try:
        with np.load(dest, allow_pickle=False) as npz:
            missing = [k for k in NETWORK_KEYS if k not in npz.files]
    except (OSError, ValueError, EOFError) as err:
        raise DataError(f"network {network}: not an .npz file ({err})") from None
    if missing:
        raise DataError(f"network {network}: lacks {', '.join(missing)} (expected {', '.join(NETWORK_KEYS)})")
    return NETWORK


def put_scores(scores: Path, dest: Path) -> str:
    """Copy a tidy ``scores.csv`` to ``dest`` after checking its columns."""
    try:
        with open(scores, newline="", encoding="utf-8") as f:
            header = next(csv.reader(f), [])
    except (OSError, UnicodeDecodeError) as err:
        raise DataError(f"scores {scores}: cannot be read ({err})") from None
    if tuple(header) != COLUMNS:
        raise DataError(f"scores {scores}: columns {header}, expected {','.join(COLUMNS)}")
    _copy("scores", scores, dest)
    return SCORES


def write_meta(tmp: Path, name: str, k: int, lineage: dict[str, Any], files: list[str]) -> None:
    """``lineage.json`` then ``manifest.json`` for version ``k``, every file read-only and fsynced."""
    _replace(tmp / LINEAGE, json.dumps(lineage, indent=2, sort_keys=True) + "\n")
    entries = {}
    for file in [*files, LINEAGE]:
        path = tmp / file
        path.chmod(0o444)
        fsync(path)
        entries[file] = {"sha256": sha256(path), "size": path.stat().st_size}
    manifest = {"format": FORMAT, "name": name, "version": k, "files": entries}
    _replace(tmp / MANIFEST, json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    (tmp / MANIFEST).chmod(0o444)
    fsync_dir(tmp)


def _replace(path: Path, text: str) -> None:
    # Within the unpublished temporary directory: a retry with another number rewrites these two files.
    part = path.with_name(f".{path.name}.part")
    with open(part, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    part.replace(path)


def fsync(path: Path) -> None:
    """Flush a file's data to the disk, so a rename that publishes it never exposes lost data."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


__all__ = [
    "FORMAT",
    "LINEAGE",
    "MANIFEST",
    "MODEL",
    "NETWORK",
    "NETWORK_KEYS",
    "REMOVED",
    "SCORES",
    "SkillRef",
    "StoredVersion",
    "check_name",
    "git_commit",
    "log_record",
    "parse_ref",
    "read_version",
    "sha256",
]
