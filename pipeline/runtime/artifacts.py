"""Atomic save and load of stage outputs.

Every file is written to a temporary name in its destination directory and moved into place with
``os.replace``, so a reader sees either the old complete file or the new complete one, never half a
file; an interrupted write leaves only a ``.tmp-*`` file, which nothing reads.

Lists of records (demonstrations, rollouts) go into one ``.npz``: arrays under ``<i>/<field>``, and
everything else (names, indices, small reports) as JSON under ``__meta__`` -- so loading never needs
``allow_pickle``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
from collections.abc import Callable, Collection, Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

_META = "__meta__"


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success move it onto ``path``, on failure delete it.

    The temporary name keeps ``path``'s suffix because some writers (``np.savez``) append their own
    suffix to names that lack it.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.tmp-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    # mkstemp creates 0600; artifacts are ordinary files, readable as the umask allows.
    umask = os.umask(0)
    os.umask(umask)
    tmp.chmod(0o666 & ~umask)
    try:
        yield tmp
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_with(path: str | os.PathLike[str], writer: Callable[[Path], Any]) -> Path:
    """Call ``writer(tmp_path)`` (e.g. ``model.save``) and move the result onto ``path`` atomically."""
    with atomic_path(path) as tmp:
        writer(tmp)
    return Path(path)


def save_text(path: str | os.PathLike[str], text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def save_json(path: str | os.PathLike[str], obj: Any) -> Path:
    return save_text(path, json.dumps(to_jsonable(obj), indent=2, sort_keys=True) + "\n")


def load_json(path: str | os.PathLike[str]) -> Any:
    return json.loads(Path(path).read_text(encoding="utf-8"))


def to_jsonable(obj: Any) -> Any:
    """Plain JSON types from dataclasses, enums, numpy scalars/arrays and paths."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if hasattr(obj, "value") and hasattr(obj, "name") and type(obj).__module__ != "builtins":
        return to_jsonable(obj.value)  # enums
    return obj


def save_records(path: str | os.PathLike[str], records: Iterable[Mapping[str, Any]]) -> Path:
    """Save a list of flat records; ndarray fields become npz arrays, the rest JSON metadata."""
    arrays: dict[str, np.ndarray] = {}
    meta: list[dict[str, Any]] = []
    for i, record in enumerate(records):
        fields: dict[str, Any] = {}
        for key, value in record.items():
            if isinstance(value, np.ndarray):
                arrays[f"{i}/{key}"] = value
            else:
                fields[key] = to_jsonable(value)
        meta.append(fields)
    arrays[_META] = np.array(json.dumps(meta))
    with atomic_path(path) as tmp:
        np.savez(tmp, **arrays)
    return Path(path)


def load_records(path: str | os.PathLike[str], skip: Collection[str] = ()) -> list[dict[str, Any]]:
    """Inverse of :func:`save_records`; the array fields named in ``skip`` are left unread (absent)."""
    with np.load(path, allow_pickle=False) as npz:
        meta = json.loads(str(npz[_META]))
        records = [dict(m) for m in meta]
        for key in npz.files:
            if key == _META:
                continue
            i, field = key.split("/", 1)
            if field not in skip:
                records[int(i)][field] = npz[key]
    return records


def record_of(obj: Any) -> dict[str, Any]:
    """A dataclass instance (Demonstration, AlignedDemo) as a record for :func:`save_records`."""
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


def from_record(cls: type, record: Mapping[str, Any]) -> Any:
    """Rebuild a dataclass from a record, ignoring fields the class does not (or no longer) have."""
    names = {f.name for f in dataclasses.fields(cls)}
    return cls(**{k: v for k, v in record.items() if k in names})


__all__ = [
    "atomic_path",
    "from_record",
    "load_json",
    "load_records",
    "record_of",
    "save_json",
    "save_records",
    "save_text",
    "to_jsonable",
    "write_with",
]
