"""Run directories: where a configuration's artifacts live, and which of them are complete.

Layout of one run directory (``<run_root>/<exp.name>/<variant>``; in a sweep
``multirun/<date>/<time>/<exp.name>/<variant>``)::

    .hydra/                Hydra's record of the composed config and overrides
    pipeline.log           Hydra job log
    ingest/ align/ ...     one directory per stage; ``done.json`` in it is written LAST
    scores.csv metrics.json recording.rrd

``<variant>`` is the sorted override string without ``stage`` and the keys that do not change
results (Hydra's ``job.override_dirname`` with ``exclude_keys``), ``default`` when there is none; so
the same command line always lands in the same directory and a later ``stage=...`` call finds the
artifacts the earlier stages left.  A ``data.files`` value is named by the files' stems and a short hash
of the value as typed (``data.files=geomagic1_2016-11-29-21-49-47-1a2b3c``), not by its whole path.

A failed run leaves only complete stages: the stage that failed loses its directory
(:meth:`RunDir.discard_incomplete`), and a run directory left with nothing but the launcher's records is
removed (:func:`remove_unused_run_dir`), so no directory of a run that never completed a stage is left to
look like one.

A stage's ``done.json`` carries a *key*: a hash of the config sections and of the code (its module and
every project module it imports, :mod:`pipeline.runtime.code_digest`) of the stage and of all stages before
it.
A stage is complete for a config only if its marker exists and its key matches, so a change to a
stage's code makes its artifacts, and those of every stage after it, out of date instead of reused.  This
lets ``stage=grow_idmp idmp.max_increments=40`` (a new run directory, because the overrides differ)
adopt the ingest/align/fit_dmp artifacts of a sibling run directory whose keys match -- they do not
depend on ``idmp`` -- instead of asking the user to re-run them.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import tempfile
import time
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pipeline.runtime import artifacts
from pipeline.runtime.code_digest import code_digest

DONE = "done.json"
#: Override keys that select what to run or where, not what is computed.
NON_RESULT_KEYS = (
    "stage",
    "run_root",
    "run_dir",
    "params_file",
    "experiment",
    "adopt",
    "record",
    "progress",
    "threads",
    "jobs",
    "skills.store",
)
_MAX_NAME = 80


class MissingInputError(RuntimeError):
    """A stage's input artifacts are absent or out of date; the message names the stage to run first."""


#: The override whose value names files: shown by their stems (:func:`files_label`), not their paths.
FILES_KEY = "data.files"
#: Hex digits of the hash that tells apart ``data.files`` values with the same stems.
_FILES_HASH = 6
#: Longest run of joined stems in a ``data.files`` label, before its hash.
_MAX_STEMS = 40
_UNSAFE = re.compile(r"[^A-Za-z0-9._=,+-]+")
_GLOB = re.compile(r"[*?\[\]]")
#: Suffixes of recordings (pipeline.logs.sources), dropped from a stem.
_RECORDING_SUFFIXES = (".mcap", ".db3", ".bag")


def _split_items(raw: str) -> list[str]:
    """``raw`` (Hydra's overrides joined by ``,``) split at the commas outside brackets and quotes: a list
    value (``data.files=[a,b]``) is one item."""
    items: list[str] = []
    depth, quote, start = 0, "", 0
    for i, ch in enumerate(raw):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth = max(depth - 1, 0)
        elif ch == "," and depth == 0:
            items.append(raw[start:i])
            start = i + 1
    items.append(raw[start:])
    return items


def _stem(entry: str) -> str:
    """A recording's name without folders and its recording suffix; a glob keeps its folder's name
    (``recordings/*.mcap`` -> ``recordings``), since its own stem says nothing."""
    path = PurePosixPath(entry.strip().strip("'\"").replace("\\", "/").rstrip("/"))
    name = path.name
    for suffix in _RECORDING_SUFFIXES:
        if name.lower().endswith(suffix) and len(name) > len(suffix):
            name = name[: -len(suffix)]
            break
    if _GLOB.search(name):
        name = "-".join(p for p in (path.parent.name, _GLOB.sub("", name)) if p)
    return _UNSAFE.sub("_", name).strip("_.-")


def files_label(value: str) -> str:
    """The run-directory name of a ``data.files`` value: its files' stems joined by ``+`` (at most
    :data:`_MAX_STEMS` characters) and a hash of ``value`` -- readable, and distinct for two paths with
    the same stem (``a/s.mcap`` and ``b/s.mcap``)."""
    inner = value.strip()
    if inner.startswith("[") and inner.endswith("]"):
        inner = inner[1:-1]
    stems = "+".join(s for s in (_stem(e) for e in _split_items(inner)) if s)[:_MAX_STEMS].strip("+_.-")
    digest = hashlib.sha1(value.encode()).hexdigest()[:_FILES_HASH]
    return f"{stems}-{digest}" if stems else digest


def _readable(item: str) -> str:
    key, sep, value = item.partition("=")
    return f"{key}={files_label(value)}" if sep and key.lstrip("+~") == FILES_KEY else item


def variant_name(override_dirname: str | None) -> str:
    """A file-system-safe, stable directory name for a set of overrides (a ``data.files`` value by
    :func:`files_label`)."""
    raw = override_dirname or ""
    if not raw:
        return "default"
    readable = ",".join(_readable(item) for item in _split_items(raw))
    name = _UNSAFE.sub("_", readable).strip("_.") or "default"
    if len(name) > _MAX_NAME:
        digest = hashlib.sha1(raw.encode()).hexdigest()[:10]
        name = f"{name[: _MAX_NAME - 11]}-{digest}"
    return name


def resolve_run_dir(explicit: str | None, root: str, experiment: str, override_dirname: str | None) -> str:
    """The run directory: ``explicit`` if given (DVC uses a fixed one), else derived from the config."""
    if explicit:
        return str(explicit)
    return str(Path(root) / experiment / variant_name(override_dirname))


def register_resolvers() -> None:
    """Resolvers used by ``conf/config.yaml``'s ``hydra.run``/``hydra.sweep`` settings."""
    if not OmegaConf.has_resolver("variant_name"):
        OmegaConf.register_new_resolver("variant_name", variant_name)
    if not OmegaConf.has_resolver("run_dir"):
        OmegaConf.register_new_resolver("run_dir", resolve_run_dir)
    if not OmegaConf.has_resolver("non_result_keys"):
        OmegaConf.register_new_resolver("non_result_keys", lambda: list(NON_RESULT_KEYS))


@dataclass(frozen=True)
class StageSpec:
    """What run-directory bookkeeping needs to know about a stage."""

    name: str
    needs: tuple[str, ...]
    sections: tuple[str, ...]
    #: the stage's module (e.g. ``"pipeline.stages.align"``), whose code is part of the key; "" for none
    module: str = ""


def _section_digest(cfg: DictConfig, sections: Sequence[str]) -> dict[str, Any]:
    return {s: OmegaConf.to_container(cfg[s], resolve=True, enum_to_str=True) for s in sections if s in cfg}


def stage_keys(cfg: DictConfig, specs: Sequence[StageSpec]) -> dict[str, str]:
    """Key of every stage: hash of its config sections, its code and the keys of the stages it needs."""
    keys: dict[str, str] = {}
    for spec in specs:
        payload = {
            "stage": spec.name,
            "config": _section_digest(cfg, spec.sections),
            "needs": {n: keys[n] for n in spec.needs},
        }
        if spec.module:
            payload["code"] = code_digest(spec.module)
        keys[spec.name] = hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]
    return keys


class RunDir:
    """One run directory and the completion state of its stages."""

    def __init__(self, path: str | os.PathLike[str], specs: Sequence[StageSpec], keys: Mapping[str, str]):
        self.path = Path(path)
        self.specs = {s.name: s for s in specs}
        self.order = [s.name for s in specs]
        self.keys = dict(keys)

    def stage_dir(self, name: str) -> Path:
        return self.path / name

    def marker(self, name: str, base: Path | None = None) -> dict[str, Any] | None:
        path = (base or self.path) / name / DONE
        try:
            return artifacts.load_json(path)
        except (FileNotFoundError, NotADirectoryError, PermissionError, json.JSONDecodeError):
            return None  # no complete stage there: never run, a file, unreadable, or cut short

    def is_complete(self, name: str, base: Path | None = None) -> bool:
        mark = self.marker(name, base)
        return mark is not None and mark.get("key") == self.keys[name]

    def complete_stages(self) -> list[str]:
        return [n for n in self.order if self.is_complete(n)]

    def downstream(self, name: str) -> list[str]:
        """Stages that (transitively) consume ``name``'s artifacts."""
        out: list[str] = []
        for n in self.order:
            if n != name and (name in self.specs[n].needs or any(u in out for u in self.specs[n].needs)):
                out.append(n)
        return out

    def ancestors(self, name: str) -> list[str]:
        seen: list[str] = []
        todo = list(self.specs[name].needs)
        while todo:
            n = todo.pop()
            if n not in seen:
                seen.append(n)
                todo.extend(self.specs[n].needs)
        return [n for n in self.order if n in seen]

    def discard_incomplete(self, name: str) -> bool:
        """Remove the directory of stage ``name`` if it has no ``done.json``: what a failed or
        interrupted run of the stage left, which nothing may read.  A directory with a marker, of this
        configuration or another, is never touched.  Returns whether one was removed."""
        out = self.stage_dir(name)
        if not out.is_dir() or (out / DONE).exists():
            return False
        shutil.rmtree(out)
        return True

    def begin(self, name: str) -> Path:
        """Mark ``name`` (and everything built on it) incomplete before its outputs are replaced."""
        for n in [name, *self.downstream(name)]:
            (self.stage_dir(n) / DONE).unlink(missing_ok=True)
        out = self.stage_dir(name)
        # Outputs of an earlier run of this stage (cases since dropped, say) must not linger.
        shutil.rmtree(out, ignore_errors=True)
        out.mkdir(parents=True, exist_ok=True)
        return out

    def finish(self, name: str, started: float, outputs: Sequence[Path], **extra: Any) -> None:
        """Write the completion marker last: only now may later stages read the outputs."""
        artifacts.save_json(
            self.stage_dir(name) / DONE,
            {
                "stage": name,
                "key": self.keys[name],
                "needs": {n: self.keys[n] for n in self.specs[name].needs},
                # the code part of the key, so that a person can see why a stage is out of date
                "code": code_digest(self.specs[name].module) if self.specs[name].module else None,
                "finished_unix": time.time(),
                "duration_s": time.time() - started,
                "outputs": sorted(os.path.relpath(p, self.stage_dir(name)) for p in outputs),
                **extra,
            },
        )

    def ensure_inputs(self, name: str, search: Sequence[Path] = ()) -> list[tuple[str, Path]]:
        """Make every stage ``name`` depends on complete here, adopting matching ones from ``search``.

        Returns the (stage, source run dir) pairs adopted; raises :class:`MissingInputError` naming the
        stages to run first when some are neither here nor adoptable.
        """
        adopted: list[tuple[str, Path]] = []
        missing: list[str] = []
        for need in self.ancestors(name):
            if self.is_complete(need):
                continue
            source = self._find_elsewhere(need, search)
            if source is None:
                missing.append(need)
                continue
            self._adopt(need, source)
            adopted.append((need, source))
        if missing:
            first = missing[0]
            listed = ",".join(missing)
            raise MissingInputError(
                f"stage '{name}' needs the artifacts of stage '{first}', which are missing or out of date "
                f"(config or code changed) for this configuration in {self.path}.\n"
                f"Run stage '{first}' first, with the same overrides: "
                f"python -m pipeline 'stage=[{listed}]' ...  (or stage=all)"
            )
        return adopted

    def _find_elsewhere(self, need: str, search: Sequence[Path]) -> Path | None:
        for root in search:
            if not root.is_dir():
                continue
            for candidate in sorted(root.iterdir()):
                if not candidate.is_dir() or candidate.resolve() == self.path.resolve():
                    continue  # a sibling file (a log beside the run directories) is no candidate
                if self.is_complete(need, candidate):
                    return candidate
        return None

    def _adopt(self, need: str, source: Path) -> None:
        """Copy (hard-link where possible) a complete stage directory into this run directory.

        Copied into a temporary directory first and renamed, so a crash leaves no half-adopted stage.
        Artifacts are only ever replaced by ``os.replace``, never modified in place, so sharing inodes is
        safe.
        """
        target = self.stage_dir(need)
        self.path.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{need}.adopt-", dir=self.path))
        try:
            shutil.copytree(source / need, tmp, dirs_exist_ok=True, copy_function=_link_or_copy)
            if target.exists():
                shutil.rmtree(target)
            tmp.replace(target)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise


def remove_unused_run_dir(path: Path, records: Collection[str] = ()) -> bool:
    """Remove the run directory ``path`` if it holds nothing but ``records`` (the launcher's files:
    Hydra's ``.hydra`` and job log): what a run that failed before completing any stage leaves.

    Only those entries are deleted and the directory is removed only once empty, so a directory with
    anything else in it (a stage, a file of the user's) stays.  Returns whether it was removed.
    """
    try:
        entries = list(path.iterdir())
    except (FileNotFoundError, NotADirectoryError):
        return False
    if any(e.name not in records for e in entries):
        return False
    for entry in entries:
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
    try:
        path.rmdir()
    except OSError:  # something appeared meanwhile (another process): it is no longer unused
        return False
    return True


def _link_or_copy(src: str, dst: str) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


# At import, so that launcher workers (which unpickle the task function and import this module
# before composing their job's hydra.run.dir) know the resolvers too.
register_resolvers()

__all__ = [
    "DONE",
    "FILES_KEY",
    "MissingInputError",
    "NON_RESULT_KEYS",
    "RunDir",
    "StageSpec",
    "files_label",
    "register_resolvers",
    "remove_unused_run_dir",
    "resolve_run_dir",
    "stage_keys",
    "variant_name",
]
