"""``python -m pipeline.skills``: look into the skill store, export a version, remove one.

Examples::

    python -m pipeline.skills list                       # every skill, its latest version and count
    python -m pipeline.skills show obstacle@v2           # lineage, files and sizes
    python -m pipeline.skills history obstacle           # one line per version; writes obstacle_history.png
    python -m pipeline.skills export obstacle@v2 out/    # a verified copy of the version's files
    python -m pipeline.skills rm obstacle@v2 --yes       # its number is never given out again

``--store DIR`` picks the store (default ``skills`` in the current directory).  Errors are one line
``error: ...`` on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

from pipeline.runtime.cli import argument_parser
from pipeline.skills import history as skill_history
from pipeline.skills.store import DEFAULT_ROOT, MANIFEST, SkillStore, check_name, parse_ref


def _list(store: SkillStore, args: argparse.Namespace) -> None:
    names = store.names()
    if not names:
        print(f"store {store.root}: no skills")
    else:
        print(f"store {store.root}: {len(names)} skill{'s' * (len(names) != 1)}")
        rows = [("name", "latest", "versions", "removed")]
        rows += [
            (n, f"v{store.latest(n)}", str(len(store.versions(n))), str(len(store.removed(n)))) for n in names
        ]
        widths = [max(len(r[i]) for r in rows) for i in range(4)]
        for r in rows:
            print(
                "  ".join(
                    [
                        r[0].ljust(widths[0]),
                        r[1].ljust(widths[1]),
                        *(c.rjust(w) for c, w in zip(r[2:], widths[2:])),
                    ]
                )
            )
    homes = sorted(p.name for p in store.root.iterdir() if p.is_dir()) if store.root.is_dir() else []
    for name in homes:
        if _is_name(name) and (left := store.unfinished(name)):
            print(
                f"note: {name} has {len(left)} unfinished save(s) ({', '.join(p.name for p in left)}): "
                "in progress or interrupted, never read; delete them when no save is running"
            )


def _is_name(name: str) -> bool:
    try:
        check_name(name)
    except ValueError:
        return False
    return True


def _show(store: SkillStore, args: argparse.Namespace) -> None:
    stored = store.get(args.ref)
    parent = stored.parent
    print(f"{stored.ref}  {stored.directory}")
    print(f"parent: {'-' if parent is None else f'v{parent}'}  commit: {stored.lineage.get('commit')}")
    print("files:")
    width = max(len(f) for f in [*stored.files, MANIFEST])
    for file, entry in sorted(stored.files.items()):
        print(f"  {file.ljust(width)}  {entry['size']:>12,} B  sha256 {entry['sha256'][:16]}")
    print(f"  {MANIFEST.ljust(width)}  {(stored.directory / MANIFEST).stat().st_size:>12,} B")
    print("lineage:")
    print(json.dumps(stored.lineage, indent=2, sort_keys=True))


def _history(store: SkillStore, args: argparse.Namespace) -> None:
    ref = parse_ref(args.name)
    if ref.version is not None:
        raise ValueError(f"history takes a skill name, not a version: {ref.name}")
    rows = skill_history.history(store, ref.name)
    print(skill_history.table(rows))
    path = skill_history.figure(rows, args.figure or Path(f"{ref.name}_history.png"), ref.name)
    print(f"wrote figure: {path}")


def _export(store: SkillStore, args: argparse.Namespace) -> None:
    stored = store.export(args.ref, args.dest)
    files = [*sorted(stored.files), MANIFEST]
    print(f"exported {stored.ref} to {stored.directory}: {', '.join(files)}")


def _rm(store: SkillStore, args: argparse.Namespace) -> None:
    ref = parse_ref(args.ref)
    targets = store.versions(ref.name) if ref.version is None else [ref.version]
    if ref.version is not None or not targets:
        store.get(ref)  # an unknown name or version is refused before asking for --yes
    which = ", ".join(f"{ref.name}@v{k}" for k in targets)
    if not args.yes:
        raise ValueError(
            f"rm would remove {which} for good (the files are deleted and the version "
            "numbers never given out again): add --yes to do it"
        )
    removed = store.remove(ref.name, ref.version)
    print(f"removed {', '.join(f'{ref.name}@v{k}' for k in removed)}")


def parser() -> argparse.ArgumentParser:
    p = argument_parser("pipeline.skills", __doc__)
    p.add_argument("--store", type=Path, default=DEFAULT_ROOT, help="the store directory (default: skills)")
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="every skill, its latest version and count").set_defaults(run=_list)
    show = sub.add_parser("show", help="a version's lineage, files and sizes")
    show.add_argument("ref", help="NAME (the latest) or NAME@vK")
    show.set_defaults(run=_show)
    hist = sub.add_parser("history", help="every version of a skill, as a table and a figure")
    hist.add_argument("name")
    hist.add_argument("--figure", type=Path, default=None, help="the PNG (default: NAME_history.png)")
    hist.set_defaults(run=_history)
    export = sub.add_parser("export", help="copy a version's files, verified, into a new directory")
    export.add_argument("ref", help="NAME@vK (NAME: the latest)")
    export.add_argument("dest", type=Path)
    export.set_defaults(run=_export)
    rm = sub.add_parser("rm", help="remove a version (or every version); numbers are never reused")
    rm.add_argument("ref", help="NAME@vK, or NAME for every version")
    rm.add_argument("--yes", action="store_true", help="really remove")
    rm.set_defaults(run=_rm)
    return p


_warned: set[str] = set()


def _warning(message, category, filename, lineno, file=None, line=None) -> None:
    # The store looks at a directory once per question asked: say each oddity once.
    if str(message) not in _warned:
        _warned.add(str(message))
        print(f"warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    store = SkillStore(args.store)
    with warnings.catch_warnings():
        warnings.showwarning = _warning
        try:
            args.run(store, args)
        except (ValueError, OSError) as err:  # DataError, ConfigError, UnknownSkillError are ValueErrors
            print(f"error: {err}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
