"""A skill's versions side by side: what each was learned from, how far it grew, how well it ran.

:func:`history` gives one :class:`HistoryRow` per version (every file verified), :func:`table` lays
them out as aligned text, :func:`figure` draws Algorithm 1's error over all the versions' increments
and, per version, the network's size and the first second's tracking error.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import idmp
from pipeline.contracts import scores as score_table
from pipeline.contracts.runs import PAPER_CONTROLLER
from pipeline.figures import skill_history
from pipeline.skills.store import SkillStore, StoredVersion

MM = 1e3
FIRST_SECOND = "first_second_rmse_m"
RMSE = "rmse_m"


@dataclass(frozen=True)
class HistoryRow:
    """One version of a skill.

    Attributes
    ----------
    version, parent : int, int or None
    created, commit : str
        From the lineage (``created`` is informational only).
    kind : str
        ``DMP``, ``DMPPlus``, ``IDMP``, ``multi-style`` (an IDMP of several styles) or
        ``TransitionState``.
    n_kernels, n_increments : int
        The base DMP's kernels; the enhancement nodes grown so far (cumulative over versions).
    logs : tuple of str
        File names of the logs it was learned from.
    demos : tuple of str
        ``case[i,j]`` per case of the demonstrations used.
    n_centres : int or None
        The stored network's centres; None without a network.
    first_second_mm, rmse_mm : float or None
        ``incremental_nn``'s ``first_second_rmse_m`` and ``rmse_m`` in mm, mean over cases, from the
        version's ``scores.csv``; None without one (or without those rows).
    errors : ndarray
        Algorithm 1's e of the model at m = 0..M (empty for a model that did not grow).
    own_from : int
        The first m of ``errors`` grown for this version; those before are its parent's.
    """

    version: int
    parent: int | None
    created: str
    commit: str
    kind: str
    n_kernels: int
    n_increments: int
    logs: tuple[str, ...]
    demos: tuple[str, ...]
    n_centres: int | None
    first_second_mm: float | None
    rmse_mm: float | None
    errors: np.ndarray
    own_from: int


def model_kind(model: Any) -> str:
    """What a loaded model is, in the history's words."""
    if isinstance(model, idmp.IDMP):
        return "multi-style" if len(model.styles_) > 1 else "IDMP"
    return type(model).__name__


def _n_kernels(model: Any) -> int:
    for base in (model, getattr(model, "dmp", None), getattr(model, "base", None)):
        if base is not None and hasattr(base, "n_kernels"):
            return int(base.n_kernels)
    return 0


def _n_increments(model: Any) -> int:
    if isinstance(model, idmp.IDMP):
        return int(model.n_increments_)
    if isinstance(model, idmp.TransitionState):
        return int(model.n_nodes)
    return 0


def _demos(entries: list[dict[str, Any]]) -> tuple[str, ...]:
    by_case: dict[str, list[str]] = defaultdict(list)
    for d in entries:
        by_case[str(d.get("case", "?"))].append(str(d.get("index", "?")))
    return tuple(f"{case}[{','.join(idx)}]" for case, idx in by_case.items())


def _scores(stored: StoredVersion) -> tuple[float | None, float | None]:
    if stored.scores_path is None:
        return None, None
    rows = [r for r in score_table.read(stored.scores_path) if r.method == PAPER_CONTROLLER.value]

    def mean_mm(metric: str) -> float | None:
        values = [r.value for r in rows if r.metric == metric]
        return float(np.mean(values)) * MM if values else None

    return mean_mm(FIRST_SECOND), mean_mm(RMSE)


def row(stored: StoredVersion, parent_errors: np.ndarray | None = None) -> HistoryRow:
    """The history row of one verified version; ``parent_errors``: its parent's ``errors``."""
    model = stored.model()
    errors = np.asarray(getattr(model, "errors_", np.zeros(0)), float)
    own_from = 0
    # A version that kept growing its parent's IDMP repeats the parent's errors first.
    if (
        parent_errors is not None
        and 0 < parent_errors.size <= errors.size
        and np.array_equal(errors[: parent_errors.size], parent_errors)
    ):
        own_from = parent_errors.size
    network = stored.network()
    first_second, rmse = _scores(stored)
    lineage = stored.lineage
    return HistoryRow(
        version=stored.version,
        parent=lineage.get("parent"),
        created=str(lineage.get("created", "")),
        commit=str(lineage.get("commit", "unknown")),
        kind=model_kind(model),
        n_kernels=_n_kernels(model),
        n_increments=_n_increments(model),
        logs=tuple(Path(str(e.get("path", "?"))).name for e in lineage.get("logs", [])),
        demos=_demos(lineage.get("demos", [])),
        n_centres=None if network is None else int(np.shape(network["centres"])[0]),
        first_second_mm=first_second,
        rmse_mm=rmse,
        errors=errors,
        own_from=own_from,
    )


def history(store: SkillStore, name: str) -> list[HistoryRow]:
    """Every version of ``name`` (removed ones left out), oldest first, each verified.

    Raises
    ------
    UnknownSkillError
        If the store holds no version of ``name``.
    pipeline.runtime.errors.DataError
        If a version is damaged (named with its file).
    """
    versions = store.versions(name)
    if not versions:
        store.get(name)  # raises UnknownSkillError, listing what the store holds
    rows: list[HistoryRow] = []
    errors: dict[int, np.ndarray] = {}
    for k in versions:
        stored = store.get(name, k)
        r = row(stored, errors.get(stored.lineage.get("parent")))
        errors[k] = r.errors
        rows.append(r)
    return rows


COLUMNS = (
    ("version", "version"),
    ("parent", "parent"),
    ("created", "created"),
    ("commit", "commit"),
    ("kind", "kind"),
    ("kernels", "n_kernels"),
    ("increments", "n_increments"),
    ("logs", "logs"),
    ("demos", "demos"),
    ("centres", "n_centres"),
    ("first_s_mm", "first_second_mm"),
    ("rmse_mm", "rmse_mm"),
)
_RIGHT = {"version", "parent", "kernels", "increments", "centres", "first_s_mm", "rmse_mm"}


def _cell(column: str, value: Any) -> str:
    if value is None:
        return "-"
    if column in ("version", "parent"):
        return f"v{value}"
    if column == "commit":
        return value[:10]
    if isinstance(value, tuple):
        return ",".join(value) or "-"
    if isinstance(value, float):
        return f"{value:.3f}"
    return str(value)


def table(rows: list[HistoryRow]) -> str:
    """The rows as aligned text columns (one header line, one line per version)."""
    cells = [[head for head, _ in COLUMNS]]
    cells += [[_cell(head, getattr(r, attr)) for head, attr in COLUMNS] for r in rows]
    widths = [max(len(line[i]) for line in cells) for i in range(len(COLUMNS))]
    lines = []
    for line in cells:
        parts = [
            c.rjust(w) if head in _RIGHT else c.ljust(w) for c, w, (head, _) in zip(line, widths, COLUMNS)
        ]
        lines.append("  ".join(parts).rstrip())
    return "\n".join(lines)


def figure(rows: list[HistoryRow], path: Path, name: str = "") -> Path:
    """Algorithm 1's e per increment over the versions, and each version's network and first second."""
    segments = [
        skill_history.Segment(
            f"v{r.version} ({r.kind})", np.arange(r.own_from, r.errors.size), r.errors[r.own_from :]
        )
        for r in rows
        if r.errors.size > r.own_from
    ]
    return skill_history.figure(
        segments,
        [f"v{r.version}" for r in rows],
        [r.n_centres for r in rows],
        [r.first_second_mm for r in rows],
        Path(path),
        title=f"history of {name}" if name else "",
    )
