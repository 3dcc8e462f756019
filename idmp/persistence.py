"""Saving and loading models: one portable ``.npz`` file per model, its format named in it.

A file holds the model's arrays and, under the key ``__meta__``, a JSON object whose ``"format"`` is
``"<name>/<version>"``:

``idmp.DMP/1``
    a :class:`~idmp.DMP` or a :class:`~idmp.DMPPlus` (``meta["dmp"]["kind"]`` says which);
``idmp.IDMP/1``
    an :class:`~idmp.IDMP` with every transition state;
``idmp.TransitionState/1``
    one :class:`~idmp.TransitionState` with the DMP it was grown from.

The model modules register their formats and kinds here; this module imports none of them, so the
registry creates no import cycle, and :func:`load` returns whatever kind was saved. A format's version
goes up whenever an older reader would misread the new files; a reader refuses versions newer than
its own and keeps reading the older ones.
"""

from __future__ import annotations

import json
import os
import uuid
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

_META = "__meta__"


@dataclass(frozen=True)
class Format:
    """A file format: its name and the version this library writes (and the newest it reads)."""

    name: str
    version: int

    def __str__(self) -> str:
        return f"{self.name}/{self.version}"


#: ``reader(meta, arrays) -> model`` for the files of one format.
Reader = Callable[[dict, Mapping[str, np.ndarray]], Any]

_formats: dict[str, tuple[Format, Reader]] = {}
_kinds: dict[str, type] = {}


def register_format(fmt: Format, reader: Reader) -> Format:
    """Make :func:`load` read the files of ``fmt`` (and its older versions) with ``reader``."""
    _formats[fmt.name] = (fmt, reader)
    return fmt


def register_kind(cls: type) -> type:
    """Class decorator: a model class that files name by its class name (``meta["dmp"]["kind"]``)."""
    _kinds[cls.__name__] = cls
    return cls


def kind_class(name: str, base: type) -> type:
    """The registered class called ``name``, which must be ``base`` or a subclass of it."""
    cls = _kinds.get(name)
    if cls is None or not issubclass(cls, base):
        known = ", ".join(sorted(k for k, c in _kinds.items() if issubclass(c, base)))
        raise ValueError(f"unknown kind of {base.__name__} {name!r}: this library knows {known}")
    return cls


def save(path: str | os.PathLike, fmt: Format, meta: dict, arrays: Mapping[str, np.ndarray]) -> None:
    """Write ``arrays`` and ``meta`` (plus ``"format"``) to exactly ``path``, atomically.

    The file is written under a temporary name in the same directory and renamed onto ``path``, so
    a reader never sees a partial file and an interrupted save leaves any previous file intact.
    """
    path = Path(path)
    text = json.dumps({"format": str(fmt), **meta})
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        with open(tmp, "xb") as fh:
            np.savez(fh, **{_META: np.array(text)}, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def load(path: str | os.PathLike, expected: type | None = None) -> Any:
    """Read a model saved by this library, as the kind it was saved as.

    Parameters
    ----------
    path : str or path-like
        A file written by a model's ``save``.
    expected : type, optional
        Refuse a file whose model is not an instance of this class (what ``DMP.load``,
        ``IDMP.load``, ... pass).

    Returns
    -------
    DMP, DMPPlus, IDMP or TransitionState
        Rolling out as the saved model did, bit for bit.

    Raises
    ------
    ValueError
        If ``path`` does not exist, is not a file saved by idmp, holds a format newer than this
        library reads, or holds another kind than ``expected``.
    """
    meta, arrays = _read(Path(path))
    fmt, version, reader = _format_of(path, meta)
    try:
        model = reader(meta, arrays)
    except KeyError as err:
        raise ValueError(f"{path} is damaged: its {fmt.name}/{version} data lacks {err}") from None
    if expected is not None and not isinstance(model, expected):
        held = type(model).__name__
        raise ValueError(
            f"{path} holds {_article(held)} {held} (format {fmt.name}/{version}), not "
            f"{_article(expected.__name__)} {expected.__name__}: use idmp.load or {held}.load"
        )
    return model


def _read(path: Path) -> tuple[dict, dict[str, np.ndarray]]:
    if not path.is_file():
        raise ValueError(f"no saved skill at {path}: no such file")
    not_ours = f"{path} is not a skill saved by idmp"
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise ValueError(f"{not_ours} (not an .npz file: {err})") from None
    if not isinstance(data, np.lib.npyio.NpzFile):
        raise ValueError(f"{not_ours} (a single .npy array, not an .npz file)")
    with data:
        if _META not in data.files:
            raise ValueError(f"{not_ours} (an .npz file without its metadata)")
        try:
            meta = json.loads(str(data[_META]))
        except ValueError:
            raise ValueError(f"{not_ours} (its metadata is not JSON)") from None
        arrays = {k: data[k] for k in data.files if k != _META}
    if not isinstance(meta, dict) or not isinstance(meta.get("format"), str):
        raise ValueError(f"{not_ours} (its metadata names no format)")
    return meta, arrays


def _format_of(path, meta: dict) -> tuple[Format, int, Reader]:
    name, _, version = meta["format"].rpartition("/")
    known = ", ".join(str(f) for f, _ in _formats.values())
    if name not in _formats or not version.isdigit():
        raise ValueError(
            f"{path} holds format {meta['format']!r}, which this library does not read (it reads {known})"
        )
    fmt, reader = _formats[name]
    if int(version) > fmt.version:
        raise ValueError(
            f"{path} holds format {name}/{version}, newer than this library reads ({fmt}): "
            "load it with the newer version of idmp that wrote it"
        )
    return fmt, int(version), reader


def _article(noun: str) -> str:
    return "an" if noun[:1] in "AEIOU" else "a"
