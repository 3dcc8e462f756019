"""What ``data.files`` names: files, rosbag2 directories and globs, resolved to recordings and cases.

A *recording* is what one session of a lab produces and :func:`pipeline.logs.bags.open_bag` opens:
an ``.mcap`` file, a rosbag2 directory (``metadata.yaml`` beside one or more split files), a lone
``.db3`` or a ROS 1 ``.bag``.  :func:`expand` turns the user's list into recordings:

* a glob is expanded (``**`` included) and sorted; a hit inside a rosbag2 directory (one of its
  split files) stands for that directory;
* a directory that is not a rosbag2 directory stands for every recording below it;
* the same recording named twice, however it is spelt (``a/b.mcap``, ``a/../a/b.mcap``, a symlink),
  is read once, where it first appears;
* a path that does not exist, cannot be read, or is of no known form is refused, naming it.

Each recording is a *case*, named after its file stem or directory name; two recordings with one
name in different folders (``day1/session.mcap``, ``day2/session.mcap``) get the shortest trailing
parts of their paths that tell them apart (``day1-session``, ``day2-session``), so neither is lost.
"""

from __future__ import annotations

import glob
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from pipeline.runtime.errors import DataError

__all__ = ["BAG_SUFFIXES", "Recording", "expand", "is_rosbag2_dir"]

#: File suffixes of a recording that is one file.
BAG_SUFFIXES = (".mcap", ".db3", ".bag")
_FORMS = "an .mcap, .db3 or ROS 1 .bag file, a rosbag2 directory (with metadata.yaml), or a glob"


@dataclass(frozen=True)
class Recording:
    """One recording to read, and the case its demonstrations belong to."""

    path: Path
    case: str


def is_rosbag2_dir(path: Path) -> bool:
    """Whether ``path`` is a rosbag2 directory (it holds ``metadata.yaml``)."""
    return path.is_dir() and (path / "metadata.yaml").is_file()


def _bag_root(path: Path) -> Path:
    """The rosbag2 directory a split file belongs to, or the path itself."""
    return path.parent if path.is_file() and is_rosbag2_dir(path.parent) else path


def _below(directory: Path) -> list[Path]:
    """Every recording under a directory that is not itself a bag, in sorted order."""
    found: list[Path] = []
    for root, dirs, files in os.walk(directory):
        here = Path(root)
        if is_rosbag2_dir(here):
            found.append(here)
            dirs.clear()  # its split files are that recording, not recordings of their own
            continue
        dirs.sort()
        found += [here / f for f in sorted(files) if Path(f).suffix in BAG_SUFFIXES]
    return found


def _check_readable(path: Path) -> None:
    if not os.access(path, os.R_OK | (os.X_OK if path.is_dir() else 0)):
        raise DataError(f"{path}: permission denied: it cannot be read by this user")


def _one(item: str) -> list[Path]:
    if glob.has_magic(item):
        # glob.glob, not Path.glob: the user's pattern may be absolute, which Path.glob refuses
        hits = [Path(p) for p in sorted(glob.glob(item, recursive=True))]  # noqa: PTH207
        hits = [_bag_root(p) for p in hits if p.is_dir() or p.suffix in BAG_SUFFIXES]
        if not hits:
            raise DataError(f"the pattern {item!r} matches no recording; expected {_FORMS}")
        return hits
    path = Path(item)
    if not path.exists():
        raise DataError(f"{item}: no such file or directory; expected {_FORMS}")
    _check_readable(path)
    if path.is_dir() and not is_rosbag2_dir(path):
        inside = _below(path)
        if not inside:
            raise DataError(f"{item}: a directory with no recording in it; expected {_FORMS}")
        return inside
    if path.is_file() and path.suffix not in BAG_SUFFIXES:
        raise DataError(f"{item}: unknown kind of file {path.suffix or '(no suffix)'!r}; expected {_FORMS}")
    return [_bag_root(path)]


def _case_names(paths: list[Path]) -> list[str]:
    """Each path's stem, lengthened by its parent folders where two would share a name."""
    parts = [p.resolve().with_suffix("").parts if p.is_file() else p.resolve().parts for p in paths]
    names: list[str] = []
    for i, own in enumerate(parts):
        name = own[-1]  # kept when no folder tells the two apart (one name, one folder): refused later
        for depth in range(1, len(own) + 1):
            longer = "-".join(own[-depth:])
            if all(j == i or "-".join(other[-depth:]) != longer for j, other in enumerate(parts)):
                name = longer
                break
        names.append(name)
    return names


def expand(items: str | Path | Iterable[str | Path]) -> list[Recording]:
    """The recordings ``items`` name, each once, in the order given (globs and directories sorted).

    Raises
    ------
    DataError
        An empty list; a path that does not exist or cannot be read; a glob matching no recording;
        a file of no known form.
    """
    listed = [items] if isinstance(items, (str, Path)) else list(items)
    if not listed:
        raise DataError("no log files given: data.files is empty")
    unique: dict[str, Path] = {}
    for item in listed:
        for path in _one(str(item)):
            _check_readable(path)
            unique.setdefault(os.path.realpath(path), path)
    paths = list(unique.values())
    names = _case_names(paths)
    for i, name in enumerate(names):
        if (j := names.index(name)) != i:
            raise DataError(
                f"{paths[j]} and {paths[i]} would both be case {name!r} (one name, one folder); rename one"
            )
    return [Recording(p, c) for p, c in zip(paths, names)]
