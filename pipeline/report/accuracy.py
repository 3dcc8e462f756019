"""Experiment 1 (``kind=self``): the accuracy of DMP, DMP+ and IDMP with the same initial kernels.

MSE tables (``mse_mm2`` of ``scores.csv``) on the focus case ('A' when present) and as the median over
the other cases (the LASA shapes), per kernel count and per kernel placement; the paper's ordering
IDMP < DMP+ < DMP checked in words; Figure 3 per placement and the MSE distribution over the shapes.

Kernel count, placement, method and solver are read from the records' fields (``Task.n_kernels``,
``Task.source``, ``Rollout.placement``/``method``/``solver``); scores are looked up by the case and the
rollout's ``label`` (the method column of ``scores.csv``), never by taking a name apart.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.contracts.plan import Plan
from pipeline.contracts.rollouts import Method, Rollout, placement_suffix
from pipeline.contracts.scores import Score, pivot
from pipeline.figures import accuracy, accuracy_summary
from pipeline.report.markdown import MISSING, Section, md_table

#: Headings of the placements the experiment compares; another placement is named as it is.
PLACEMENT_NAMES = {"time": "evenly spaced", "random": "random (seeded)"}
#: Column order of the tables: the paper's three methods, then the control with as many parameters.
COLUMN_ORDER = (Method.dmp, Method.dmp_plus, Method.idmp, Method.dmp_equal_params)
#: The case shown on its own (the letter of Figure 3); the others are summarised by their median.
FOCUS = "A"


@dataclass(frozen=True)
class Column:
    """One method of a placement's table, and its name in ``scores.csv``."""

    method: Method
    solver: str
    label: str


def placement_name(placement: str) -> str:
    return PLACEMENT_NAMES.get(placement, placement)


def figure_name(placement: str) -> str:
    """``fig3_accuracy_even.png`` for kernels evenly spaced in time, else
    ``fig3_accuracy_<placement>.png``."""
    return f"fig3_accuracy{placement_suffix(placement) or '_even'}.png"


def by_placement(records: Sequence[Rollout]) -> dict[str, list[Rollout]]:
    """The rollouts of each kernel placement, placements in the order the stages fitted them."""
    out: dict[str, list[Rollout]] = {}
    for r in records:
        out.setdefault(r.placement, []).append(r)
    return out


def columns(records: Sequence[Rollout]) -> list[Column]:
    """The methods of one placement's rollouts in table order (DMP+ solvers: ``local`` first)."""
    seen: dict[tuple[Method, str], str] = {}
    for r in records:
        if r.method in COLUMN_ORDER:
            seen.setdefault((r.method, r.solver), r.label)
    keys = sorted(seen, key=lambda k: (COLUMN_ORDER.index(k[0]), k[1] != "local"))  # stable: first seen
    return [Column(m, s, seen[(m, s)]) for m, s in keys]


def label_of(cols: Sequence[Column], method: Method, solver: str = "local") -> str | None:
    return next((c.label for c in cols if c.method is method and c.solver == solver), None)


def ordering(v: Mapping[str, float], cols: Sequence[Column], solver: str = "local") -> str:
    """Whether IDMP < DMP+ < DMP holds for one set of MSEs (DMP+ solved by ``solver``), in words."""
    labels = [
        label_of(cols, Method.idmp),
        label_of(cols, Method.dmp_plus, solver),
        label_of(cols, Method.dmp),
    ]
    if any(lab is None or lab not in v for lab in labels):
        return MISSING
    i, p, d = (v[lab] for lab in labels)
    if i < p < d:
        return "holds"
    broken = []
    if not i < p:
        broken.append("IDMP ≥ DMP+")
    if not p < d:
        broken.append("DMP+ ≥ DMP")
    return "no: " + ", ".join(broken)


def versus_equal(v: Mapping[str, float], cols: Sequence[Column]) -> str:
    """IDMP against the DMP with as many parameters (2n + M kernels): is growth more than parameters?"""
    i, e = label_of(cols, Method.idmp), label_of(cols, Method.dmp_equal_params)
    if i is None or e is None or i not in v or e not in v:
        return MISSING
    return "IDMP lower" if v[i] < v[e] else "DMP(2n+M) lower"


def _median(values: Sequence[float]) -> float:
    return float(np.median(values)) if values else float("nan")


def section(
    plan: Plan, records: Sequence[Rollout], scores: Sequence[Score], out: Path, default_kernels: int
) -> Section:
    """The experiment-1 section and its figures (written into ``out``).

    Parameters
    ----------
    plan : Plan
        The tasks: each names its source case and kernel count.
    records : sequence of Rollout
        The rollouts of ``fit_dmp`` and ``grow_idmp`` (Figure 3 draws them).
    scores : sequence of Score
        ``scores.csv``; the tables show its ``mse_mm2``.
    default_kernels : int
        ``dmp.n_kernels``: the kernel count of a task that names none.
    """
    mse = pivot(scores, "mse_mm2")
    kernels = lambda t: t.n_kernels if t.n_kernels is not None else default_kernels  # noqa: E731
    case_at = {(t.source, kernels(t)): t.case for t in plan.tasks}
    case_of = lambda src, n: case_at.get((src, n))  # noqa: E731
    sources = list(dict.fromkeys(t.source for t in plan.tasks))
    focus = FOCUS if FOCUS in sources else sources[0]
    others = [s for s in sources if s != focus]
    counts = sorted({kernels(t) for t in plan.tasks})
    groups = {p: (rs, columns(rs)) for p, rs in by_placement(records).items()}

    parts = ["## Experiment 1: accuracy (DMP, DMP+, IDMP with the same initial kernels)", ""]
    parts.append(
        f"Every case is fitted with the same {' and the same '.join(map(str, counts))} initial kernels; "
        "`dmp_plus` is DMP+ with the DMP+ paper's per-kernel locally weighted regression, "
        "`dmp_plus_global` the same model solved by one global least squares; `dmp_equal_params` is a DMP "
        "with as many weights per dimension as the grown IDMP (2n + M).  MSE: mean squared Euclidean "
        "error, mm² (`mse_mm2`)."
    )
    figures: list[Path] = []
    ordering_rows: list[list[str]] = []
    for placement, (group, cols) in groups.items():
        name = placement_name(placement)
        rows: list[list] = []
        for n in counts:
            c = case_of(focus, n)
            if c is not None and c in mse:
                v = mse[c]
                rows.append([str(n), f"'{focus}'", *[v.get(col.label, float("nan")) for col in cols]])
                verdicts = [ordering(v, cols), ordering(v, cols, "global"), versus_equal(v, cols)]
                ordering_rows.append([name, str(n), f"'{focus}'", *verdicts])
            if others:
                shapes = [mse[c] for c in (case_of(s, n) for s in others) if c in mse]
                med = {col.label: _median([v[col.label] for v in shapes if col.label in v]) for col in cols}
                rows.append([str(n), f"median of {len(others)}", *[med[col.label] for col in cols]])
                ordering_rows.append(
                    [name, str(n), f"median of {len(others)}", *_per_shape(med, shapes, cols)]
                )
        parts += [
            "",
            f"### Kernels placed {name}",
            "",
            md_table(["n kernels", "what", *[col.label for col in cols]], rows),
        ]
        fig3 = _figure3(focus, {n: case_of(focus, n) for n in counts}, group, cols, mse, placement, out)
        if fig3 is not None:
            figures.append(fig3)
            parts += ["", f"![Figure 3, kernels {name}]({fig3.name})"]
    if others:
        order = [col.label for _, cols in groups.values() for col in cols]
        order += [m for m in dict.fromkeys(m for v in mse.values() for m in v) if m not in order]
        dist = {}
        for n in counts:
            shapes = [mse[c] for c in (case_of(s, n) for s in others) if c in mse]
            dist[n] = {m: [v[m] for v in shapes if m in v] for m in order}
        title = f"MSE over the {len(others)} shapes other than '{focus}'"
        figures.append(accuracy_summary.figure(dist, out / "accuracy_mse_distribution.png", title=title))
        parts += ["", "![MSE distribution](accuracy_mse_distribution.png)"]
    parts += [
        "",
        "### The paper's ordering",
        "",
        "The paper reports IDMP < DMP+ < DMP in MSE; checked with DMP+ as the DMP+ paper fits it (local), "
        "with DMP+ fitted by global least squares, and IDMP against the DMP with as many parameters:",
        "",
        md_table(
            [
                "placement",
                "n",
                "on",
                "IDMP < DMP+ (local) < DMP",
                "IDMP < DMP+ (global) < DMP",
                "IDMP vs DMP(2n+M)",
            ],
            ordering_rows,
        ),
    ]
    return Section("\n".join(parts), figures)


def _per_shape(
    med: Mapping[str, float], shapes: Sequence[Mapping[str, float]], cols: Sequence[Column]
) -> list[str]:
    """The ordering cells of the median row: the verdict on the medians, and on how many shapes it holds."""

    def count(verdict: Callable[[Mapping[str, float]], str]) -> str:
        return f"{sum(verdict(v) in ('holds', 'IDMP lower') for v in shapes)}/{len(shapes)}"

    local = lambda v: ordering(v, cols)  # noqa: E731
    global_ = lambda v: ordering(v, cols, "global")  # noqa: E731
    equal = lambda v: versus_equal(v, cols)  # noqa: E731
    return [
        f"{local(med)} (per shape: holds on {count(local)})",
        f"{global_(med)} (per shape: holds on {count(global_)})",
        f"{equal(med)} (per shape: IDMP lower on {count(equal)})",
    ]


def _figure3(
    focus: str,
    cases: Mapping[int, str | None],
    group: Sequence[Rollout],
    cols: Sequence[Column],
    mse: Mapping[str, Mapping[str, float]],
    placement: str,
    out: Path,
) -> Path | None:
    """Figure 3 of one placement: the focus case (``cases``: its case per kernel count), one row per
    kernel count, a panel per method; None when the focus case has no rollouts."""
    demos, panels = {}, {}
    for n, c in cases.items():
        recs = {r.label: r for r in group if r.case == c}
        if not recs:
            continue
        demos[n] = next(iter(recs.values())).target
        panels[n] = [
            (col.label, recs[col.label].y, mse.get(c, {}).get(col.label, float("nan")))
            for col in cols
            if col.label in recs
        ]
    if not panels:
        return None
    title = f"'{focus}': demonstration (blue) vs each method (red), kernels {placement_name(placement)}"
    return accuracy.figure(demos, panels, out / figure_name(placement), title=title)
