"""A directory of named skills with immutable, numbered versions: ``NAME@v1``, ``NAME@v2``, ...

Layout (``root`` is ``skills/`` by default; a version's files: :mod:`pipeline.skills.layout`)::

    <root>/<NAME>/v<K>/model.npz       the skill, read by idmp.load
    <root>/<NAME>/v<K>/network.npz     optional: the controller's network (IncrementalRBF.state())
    <root>/<NAME>/v<K>/scores.csv      optional: the run's scores (experiment,case,method,metric,value)
    <root>/<NAME>/v<K>/lineage.json    where the version came from (see :meth:`SkillStore.save`)
    <root>/<NAME>/v<K>/manifest.json   sha256 and size of every other file, written last
    <root>/<NAME>/v<K>/removed.json    only in a removed version (a tombstone: its files are gone)
    <root>/<NAME>/.tmp-*/              a save in progress, or one a crash interrupted: never read

A version is published by one ``os.rename`` of a complete temporary directory (manifest last, every
file fsynced) onto ``v<K>``, in the same directory, so on the same filesystem.  Renaming a directory
onto a non-empty one fails, so two writers that pick the same ``K`` cannot both win: the loser
rewrites its lineage and manifest for the next free number and tries again.  A removed version keeps
its directory as a tombstone holding ``removed.json``, so that rename keeps failing there and no
number is ever given out twice.  Files of a published version are never written again (they are
read-only too), and :meth:`SkillStore.get` checks every one against the manifest.
"""

from __future__ import annotations

import errno
import json
import logging
import os
import shutil
import tempfile
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.runtime import artifacts
from pipeline.runtime.errors import ConfigError
from pipeline.skills.layout import (
    MANIFEST,
    MODEL,
    NAME_RE,
    NETWORK,
    REF_FORM,
    REMOVED,
    SCORES,
    VERSION_DIR_RE,
    SkillRef,
    StoredVersion,
    check_name,
    fsync,
    fsync_dir,
    git_commit,
    log_record,
    parse_ref,
    put_model,
    put_network,
    put_scores,
    read_version,
    umask,
    write_meta,
)

log = logging.getLogger(__name__)

DEFAULT_ROOT = Path("skills")
TMP_PREFIX = ".tmp-"
#: Lineage keys the store fills itself (the caller's values for them are replaced).
STORE_KEYS = ("name", "version", "parent")
_OCCUPIED = (errno.EEXIST, errno.ENOTEMPTY, errno.ENOTDIR, errno.EISDIR)


class UnknownSkillError(ConfigError):
    """A name or version the store does not hold; the message lists what it holds."""


class SkillStoreWarning(UserWarning):
    """Something in the store directory that is not a skill or a version, and is ignored."""


@dataclass
class _Listing:
    live: dict[int, Path]
    removed: dict[int, Path]
    used: set[int]  # every number given out, live, removed or not a directory
    unfinished: list[Path]


class SkillStore:
    """The skills under ``root`` (created on the first :meth:`save`).

    Parameters
    ----------
    root : Path
        The store directory, ``skills/`` at the project root by default (:data:`DEFAULT_ROOT`).
    """

    def __init__(self, root: str | os.PathLike[str] = DEFAULT_ROOT) -> None:
        self.root = Path(root)

    # -- reading ------------------------------------------------------------------------------------
    def names(self) -> list[str]:
        """Skills with at least one version that is not removed, sorted."""
        if not self.root.is_dir():
            return []
        out = []
        for entry in sorted(self.root.iterdir()):
            if entry.name.startswith(".") or not entry.is_dir():
                continue
            if not NAME_RE.fullmatch(entry.name):
                _warn(f"{entry} is not a skill name ({REF_FORM}): ignored")
            elif self._list(entry.name).live:
                out.append(entry.name)
        return out

    def versions(self, name: str) -> list[int]:
        """The versions of ``name`` that are not removed, ascending (damaged ones included)."""
        return sorted(self._list(check_name(name)).live)

    def removed(self, name: str) -> list[int]:
        """The removed versions of ``name``: their numbers are never given out again."""
        return sorted(self._list(check_name(name)).removed)

    def unfinished(self, name: str) -> list[Path]:
        """``.tmp-*`` directories of ``name``: saves in progress, or interrupted ones (never read)."""
        return self._list(check_name(name)).unfinished

    def latest(self, name: str) -> int | None:
        """The highest version of ``name`` that is not removed, or None."""
        versions = self.versions(name)
        return versions[-1] if versions else None

    def exists(self, ref: str | SkillRef) -> bool:
        """Whether ``ref`` names a version (``NAME``: any version) that is not removed."""
        ref = parse_ref(ref)
        versions = self.versions(ref.name)
        return bool(versions) if ref.version is None else ref.version in versions

    def get(self, ref: str | SkillRef, version: int | None = None) -> StoredVersion:
        """One version, every file verified against its manifest.

        Parameters
        ----------
        ref : str or SkillRef
            ``NAME`` or ``NAME@vK``.
        version : int, optional
            The version when ``ref`` is a bare name; None: the latest.

        Raises
        ------
        UnknownSkillError
            For a name or version the store does not hold (or that was removed), listing what it holds.
        pipeline.runtime.errors.DataError
            For a damaged version, naming it and the file (see :func:`read_version`).
        """
        ref = parse_ref(ref)
        if version is not None and ref.version is not None and version != ref.version:
            raise ConfigError(f"{ref} asked for as version {version}: name one version")
        k = ref.version if ref.version is not None else version
        listing = self._list(ref.name)
        if k is None:
            if not listing.live:
                raise self._unknown(ref)
            k = max(listing.live)
        if k not in listing.live:
            raise self._unknown(SkillRef(ref.name, k))
        return read_version(listing.live[k], ref.name, k)

    # -- writing ------------------------------------------------------------------------------------
    def save(
        self,
        name: str,
        *,
        model: str | os.PathLike[str] | Any,
        lineage: Mapping[str, Any],
        network: str | os.PathLike[str] | Mapping[str, np.ndarray] | None = None,
        scores: str | os.PathLike[str] | None = None,
        parent: int | None,
    ) -> StoredVersion:
        """Add a new version of ``name`` (the next free number), atomically; never overwrite one.

        Parameters
        ----------
        name : str
            The skill (letters, digits, ``_ . -``; created if new).
        model : path or model
            A file :func:`idmp.load` reads, or a model with ``save(path)`` (DMP, IDMP, ...).
        lineage : mapping
            JSON-able record of where the version came from.  Keys by convention: ``logs``
            (``[{path, sha256}]``, see :func:`log_record`), ``demos`` (``[{case, index}]``),
            ``config`` (the composed config, a dict), ``commit`` (default: :func:`git_commit`),
            ``created`` (ISO time, default now; informational only), ``arm`` and ``scene`` (what
            the network was learned on, free values); anything else is kept as it is.  The
            store sets ``name``, ``version`` and ``parent``.
        network : path or mapping, optional
            An ``.npz`` of :data:`NETWORK_KEYS`, or those arrays (``IncrementalRBF.state()``).
        scores : path, optional
            A tidy ``scores.csv`` (columns ``experiment,case,method,metric,value``).
        parent : int or None
            The version this one was learned from; it must exist.

        Returns
        -------
        StoredVersion
            The saved version, verified.

        Raises
        ------
        UnknownSkillError
            If ``parent`` is not a version of ``name``.
        pipeline.runtime.errors.DataError
            If ``model``, ``network`` or ``scores`` is not what it should be (named).
        """
        check_name(name)
        if parent is not None and not self.exists(SkillRef(name, int(parent))):
            raise self._unknown(SkillRef(name, int(parent)), what="parent ")
        record = {k: v for k, v in artifacts.to_jsonable(dict(lineage)).items() if k not in STORE_KEYS}
        record.setdefault("logs", [])
        record.setdefault("demos", [])
        record.setdefault("config", {})
        record.setdefault("commit", git_commit())
        record.setdefault("created", datetime.now(UTC).isoformat(timespec="seconds"))
        try:
            json.dumps(record)
        except (TypeError, ValueError) as err:
            raise ConfigError(f"lineage of {name}: not JSON-able ({err})") from None
        home = self.root / name
        home.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=TMP_PREFIX, dir=home))
        try:
            tmp.chmod(0o777 & ~umask())  # mkdtemp makes 0700; a version is readable as the umask allows
            files = [put_model(model, tmp / MODEL)]
            if network is not None:
                files.append(put_network(network, tmp / NETWORK))
            if scores is not None:
                files.append(put_scores(Path(scores), tmp / SCORES))
            k = self._next(name)
            while True:
                write_meta(tmp, name, k, {"name": name, "version": k, "parent": parent, **record}, files)
                try:
                    tmp.rename(home / f"v{k}")
                    break
                except OSError as err:
                    if err.errno not in _OCCUPIED:
                        raise
                    # Another writer took v<k> since we looked: take the next free number instead.
                    log.debug("%s: v%d taken meanwhile, trying the next free number", name, k)
                    k = max(k + 1, self._next(name))
            fsync_dir(home)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)  # gone already once renamed
        return read_version(home / f"v{k}", name, k)

    def export(self, ref: str | SkillRef, dest: str | os.PathLike[str]) -> StoredVersion:
        """Copy a version's files, verified before and after, into the new directory ``dest``.

        ``dest`` must not exist or be empty; it appears complete or not at all.  The copy is a
        version directory of its own (:func:`read_version` verifies it; ``model.npz`` loads with
        :func:`idmp.load`).
        """
        source = self.get(ref)
        dest = Path(dest)
        if dest.exists() and (not dest.is_dir() or any(dest.iterdir())):
            raise ConfigError(f"{dest} exists and is not an empty directory: export writes a new one")
        dest.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}{TMP_PREFIX}", dir=dest.parent))
        try:
            tmp.chmod(0o777 & ~umask())
            for file in [*source.files, MANIFEST]:
                shutil.copyfile(source.directory / file, tmp / file)  # content only: the copy is writable
                fsync(tmp / file)
            read_version(tmp, source.name, source.version)
            fsync_dir(tmp)
            tmp.rename(dest)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return read_version(dest, source.name, source.version)

    def remove(self, name: str, version: int | None = None) -> list[int]:
        """Remove one version (or every version) of ``name``; the numbers are never given out again.

        The version's directory stays as a tombstone holding only ``removed.json`` (what it held and
        when it was removed), so a later :meth:`save` cannot take its number.

        Returns
        -------
        list of int
            The versions removed.
        """
        listing = self._list(check_name(name))
        if version is None:
            if not listing.live:
                raise self._unknown(SkillRef(name))
            targets = sorted(listing.live)
        elif version in listing.live:
            targets = [version]
        else:
            raise self._unknown(SkillRef(name, version))
        for k in targets:
            directory = listing.live[k]
            try:
                files = json.loads((directory / MANIFEST).read_text(encoding="utf-8")).get("files", {})
            except (OSError, ValueError, AttributeError):
                files = {}  # a damaged version can be removed too
            when = datetime.now(UTC).isoformat(timespec="seconds")
            # The tombstone first: from this moment readers skip the version, whatever is left in it.
            artifacts.save_json(
                directory / REMOVED, {"name": name, "version": k, "removed": when, "files": files}
            )
            for entry in directory.iterdir():
                if entry.name == REMOVED:
                    continue
                if entry.is_dir() and not entry.is_symlink():
                    shutil.rmtree(entry)
                else:
                    entry.unlink()
        return targets

    # -- internals ----------------------------------------------------------------------------------
    def _list(self, name: str) -> _Listing:
        listing = _Listing({}, {}, set(), [])
        home = self.root / name
        if not home.is_dir():
            return listing
        for entry in sorted(home.iterdir()):
            match = VERSION_DIR_RE.fullmatch(entry.name)
            if entry.name.startswith(TMP_PREFIX):
                listing.unfinished.append(entry)
            elif match is None:
                _warn(f"{entry} is not a version directory (v1, v2, ...): ignored")
            else:
                k = int(match.group(1))
                listing.used.add(k)
                if not entry.is_dir():
                    _warn(f"{entry} is not a directory: ignored (its number stays taken)")
                elif (entry / REMOVED).exists():
                    listing.removed[k] = entry
                else:
                    listing.live[k] = entry
        return listing

    def _next(self, name: str) -> int:
        return max(self._list(name).used, default=0) + 1

    def _unknown(self, ref: SkillRef, what: str = "") -> UnknownSkillError:
        listing = self._list(ref.name)
        if not (listing.live or listing.removed):
            names = self.names()
            held = ", ".join(f"{n} ({_span(self.versions(n))})" for n in names) if names else "nothing"
            where = f"store {self.root}" if self.root.is_dir() else f"{self.root} (no store there yet)"
            return UnknownSkillError(f"no {what}skill {ref.name!r} in {where}: it holds {held}")
        live = _span(sorted(listing.live)) if listing.live else "no version left"
        gone = f"; removed: {_span(sorted(listing.removed))}" if listing.removed else ""
        if ref.version is None:
            return UnknownSkillError(f"{what}{ref.name} has {live}{gone}")
        if ref.version in listing.removed:
            try:
                when = artifacts.load_json(listing.removed[ref.version] / REMOVED).get("removed", "?")
            except (OSError, ValueError, AttributeError):
                when = "?"
            state = f"was removed ({when})"
        else:
            state = "does not exist"
        return UnknownSkillError(f"{what}{ref} {state}: {ref.name} has {live}{gone}")


def _span(versions: list[int]) -> str:
    return ", ".join(f"v{k}" for k in versions)


def _warn(message: str) -> None:
    warnings.warn(message, SkillStoreWarning, stacklevel=3)


__all__ = [
    "DEFAULT_ROOT",
    "SkillRef",
    "SkillStore",
    "SkillStoreWarning",
    "StoredVersion",
    "UnknownSkillError",
    "check_name",
    "log_record",
    "parse_ref",
    "read_version",
]
