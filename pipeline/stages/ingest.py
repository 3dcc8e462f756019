"""Stage ``ingest``: haptic logs -> segmented demonstrations.

Reads every file matched by ``data.files`` with the topics of ``data.topics``, cuts each log into
demonstrations (button pressed, or motion onset without a button) and keeps those of ``data.cases`` /
``data.demos``.  Artifact: :mod:`pipeline.contracts.demos`.
"""

from __future__ import annotations

import dataclasses
import glob
import logging
from collections.abc import Iterable
from pathlib import Path

import rerun.blueprint as rrb
from omegaconf import DictConfig

from pipeline import segment
from pipeline.contracts import demos as demos_contract
from pipeline.contracts.stage import StageContext
from pipeline.errors import DataError
from pipeline.logs.haptic_log import Topics
from pipeline.logs.reader import read_log
from pipeline.progress import progress
from pipeline.recording import log_trace, spatial3d

log = logging.getLogger(__name__)

ROOT = "/ingest"


def expand_files(pattern_or_list: str | Path | Iterable[str | Path]) -> list[Path]:
    """Expand a glob (or a list of globs/paths) into a sorted list of existing files.

    Raises
    ------
    DataError
        A pattern that matches no file, or a named file that does not exist.
    """
    items = [pattern_or_list] if isinstance(pattern_or_list, (str, Path)) else list(pattern_or_list)
    if not items:
        raise DataError("no log files given: the file list is empty")
    found: list[Path] = []
    for item in items:
        s = str(item)
        if glob.has_magic(s):
            hits = sorted(Path(p) for p in glob.glob(s, recursive=True) if Path(p).is_file())
            if not hits:
                raise DataError(f"the pattern {s!r} matches no file")
            found.extend(hits)
        elif Path(s).is_file():
            found.append(Path(s))
        else:
            raise DataError(f"{s}: no such file (expected an MCAP log)")
    return list(dict.fromkeys(found))


def source_name(path: str | Path) -> str:
    """The case a log belongs to: its file stem (``data/lasa/Angle.mcap`` -> ``Angle``)."""
    return Path(path).stem


def _inputs(data: DictConfig) -> list[Path]:
    files = expand_files(data.files if isinstance(data.files, str) else list(data.files))
    if data.cases is None:
        return files
    wanted = set(data.cases)
    files = [f for f in files if source_name(f) in wanted]
    missing = wanted - {source_name(f) for f in files}
    if missing:
        raise DataError(f"data.cases names {sorted(missing)}, but no file of data.files has that stem")
    return files


def run(ctx: StageContext) -> list[Path]:
    data = ctx.cfg.data
    files = _inputs(data)
    topics = Topics(**{k: data.topics[k] for k in ("pose", "button", "wrench", "joints")})
    kept_demos: list[segment.Demonstration] = []
    for path in progress(files, desc="ingest", unit="log", enabled=ctx.progress):
        hlog = read_log(path, topics, button_field=data.button_field, on_truncated=data.on_truncated.value)
        demos = segment.segment(hlog, min_samples=data.min_samples)
        kept = [d for d in demos if data.demos is None or d.index in set(data.demos)]
        log.info("ingest: %s -> %d demonstrations (%d kept)", path, len(demos), len(kept))
        # The case is the file stem, whatever `segment` puts in `source` (it may be the full path).
        kept_demos += [dataclasses.replace(d, source=source_name(path)) for d in kept]
    if not kept_demos:
        raise DataError(f"no demonstration found in {len(files)} file(s) of data.files={data.files}")
    return [demos_contract.save(ctx.out, kept_demos)]


def record(rec, stage_dir: Path, cfg: DictConfig) -> None:
    """``/ingest/<source>/<index>``: the raw pen-tip position over timeline ``time``."""
    for demo in demos_contract.load(stage_dir):
        log_trace(rec, f"{ROOT}/{demo.source}/{demo.index}", demo.t, demo.position)


def views(stage_dir: Path, cfg: DictConfig) -> rrb.Container | rrb.View:
    """The raw demonstrations in 3-D (from above when they lie in the z = 0 plane)."""
    demos = demos_contract.load(stage_dir) if (stage_dir / demos_contract.DEMOS).exists() else []
    return spatial3d(ROOT, "ingest: raw pen-tip positions (m)", [d.position for d in demos])
