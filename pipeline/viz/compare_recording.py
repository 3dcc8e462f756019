"""``compare.rrd``: the variants of a sweep side by side, in one rerun recording.

Written by ``python -m pipeline.tools.compare`` beside ``compare.csv``.  Every variant has its own entity
subtree, named by its swept overrides (``/variants/dmp.n_kernels=10,idmp.max_increments=20``, escaped as
rerun's entity paths need) and drawn in one colour of its own in every view::

    /variants/<variant>/rollouts/<case>/target         the target (grey), static
    /variants/<variant>/rollouts/<case>/<method>       the final IDMP rollout and the DMP's, static
    /variants/<variant>/scores/<metric>/<method>       one bar: the metric's mean over cases, static
    /variants/<variant>/growth/<case>/<method>         Algorithm 1's e per increment (timeline ``increment``)
    /summary                                           the Markdown table of compare.md, static

The blueprint overlays them: tab ``rollouts`` has one 3-D view per case with every variant's rollouts
(seen from above for planar skills), ``scores`` one bar chart per metric (bars grouped by method, one
per variant: rerun's bar charts carry no labels, so each bar's entity path names variant, metric and
method), ``growth`` one time series view per case with one named series per variant, and ``summary``
the table.  One recording rather than one per variant, because a rerun view draws the entities of one
recording only: overlaying variants needs them in the same one.

The rollouts and growth curves are read through :mod:`pipeline.contracts.rollouts` from each variant's
``fit_dmp`` and ``grow_idmp`` directories, the scores through :mod:`pipeline.contracts.scores`.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from pipeline.contracts import rollouts, scores
from pipeline.contracts.rollouts import Method, Rollout
from pipeline.contracts.scores import CHARTED, Score
from pipeline.runtime import artifacts
from pipeline.viz.recording import APP_ID, REFERENCE, log_path, log_series, planar_eye, shade

log = logging.getLogger(__name__)

COMPARE_RRD = "compare.rrd"
ROOT = "/variants"
SUMMARY = "/summary"
#: The timeline the viewer opens on: the growth curves' (the rollouts and scores are static).
OPENING_TIMELINE = "increment"
#: The methods whose rollouts are drawn: the grown skill and the DMP it is compared with.
DRAWN = (Method.idmp, Method.dmp)
#: The stage directories (in each run directory) whose rollouts are read.
ROLLOUT_STAGES = ("fit_dmp", "grow_idmp")
#: One colour per variant, in the variants' order (Tableau 10), the same in every view.
PALETTE: tuple[tuple[int, int, int], ...] = (
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
)
#: Line radii of the grown skill's rollout and the others', in screen points (rerun reads a negative
#: radius as UI points): scene units would draw a 3 cm letter and a 1 m obstacle path alike badly.
RADII = {Method.idmp: -2.0, "other": -1.0}


@dataclass(frozen=True)
class Variant:
    """One variant of a sweep.

    Attributes
    ----------
    name : str
        Its swept overrides, ``key=value`` joined by commas (its entity name, unescaped).
    run_dir : Path
        Its run directory.
    """

    name: str
    run_dir: Path


@dataclass
class _Loaded:
    """A variant's artifacts, read once: its rollouts and its score rows."""

    variant: Variant
    colour: tuple[int, int, int]
    rollouts: list[Rollout] = field(default_factory=list)
    scores: list[Score] = field(default_factory=list)

    @property
    def root(self) -> str:
        return f"{ROOT}/{rr.escape_entity_path_part(self.variant.name)}"


def variant_colour(index: int) -> tuple[int, int, int]:
    """The colour of the ``index``-th variant (the palette repeats, lighter, past ten variants)."""
    rgb = PALETTE[index % len(PALETTE)]
    return shade(rgb, min(0.6, 0.3 * (index // len(PALETTE))))


def _part(name: str) -> str:
    return rr.escape_entity_path_part(name)


def _load(variant: Variant, index: int) -> _Loaded:
    out = _Loaded(variant, variant_colour(index))
    for stage in ROLLOUT_STAGES:
        if (variant.run_dir / stage / rollouts.ROLLOUTS).exists():
            out.rollouts += rollouts.load(variant.run_dir / stage, with_history=False)
    if (variant.run_dir / scores.SCORES).exists():
        out.scores = scores.read(variant.run_dir / scores.SCORES)
    return out


def _cases(loaded: Sequence[_Loaded]) -> list[str]:
    """Every case of every variant, in the order of first appearance."""
    return list(dict.fromkeys(r.case for v in loaded for r in v.rollouts))


def _drawn(v: _Loaded) -> list[Rollout]:
    return [r for r in v.rollouts if r.method in DRAWN]


def _record_rollouts(rec: rr.RecordingStream, v: _Loaded) -> None:
    """The target and the drawn methods' final rollouts of every case: the grown skill in the variant's
    colour, the others lighter and thinner, the target grey."""
    targets: set[str] = set()
    for r in _drawn(v):
        root = f"{v.root}/rollouts/{_part(r.case)}"
        if r.case not in targets:
            label = f"{r.case} target"
            log_path(
                rec, f"{root}/target", r.target, REFERENCE, label, radius=RADII["other"], show_label=False
            )
            targets.add(r.case)
        grown = r.method is Method.idmp
        rgb = v.colour if grown else shade(v.colour, 0.5)
        radius = RADII[Method.idmp] if grown else RADII["other"]
        label = f"{v.variant.name} {r.case} {r.label}"
        log_path(rec, f"{root}/{_part(r.label)}", r.y, rgb, label, radius=radius, show_label=False)


def _means(rows: Sequence[Score], metric: str, methods: Sequence[str]) -> dict[str, float]:
    """The mean over cases of ``metric`` per method (the methods of ``methods`` that have it)."""
    values: dict[str, list[float]] = {}
    for r in rows:
        if r.metric == metric and r.method in methods:
            values.setdefault(r.method, []).append(r.value)
    return {m: float(np.mean(values[m])) for m in methods if m in values}


def _trajectory_methods(loaded: Sequence[_Loaded]) -> list[str]:
    """The method labels of the rollouts (not the simulated controllers, which share ``rmse_m``); every
    method of the scores if no variant has rollouts."""
    labels = [r.label for v in loaded for r in v.rollouts] or [r.method for v in loaded for r in v.scores]
    return list(dict.fromkeys(labels))


def _record_scores(rec: rr.RecordingStream, loaded: Sequence[_Loaded], metrics: Sequence[str]) -> None:
    """One bar per (metric, method, variant): bars grouped by method, one slot per variant in each
    group, a gap between groups, so a chart's bars of one method stand side by side by variant."""
    methods = _trajectory_methods(loaded)
    n = len(loaded)
    for metric in metrics:
        means = [_means(v.scores, metric, methods) for v in loaded]
        present = [m for m in methods if any(m in mean for mean in means)]
        for g, method in enumerate(present):
            for k, (v, mean) in enumerate(zip(loaded, means)):
                if method in mean:
                    bar = rr.BarChart([mean[method]], abscissa=[float(g * (n + 1) + k)], color=v.colour)
                    rec.log(f"{v.root}/scores/{_part(metric)}/{_part(method)}", bar, static=True)


def _record_growth(rec: rr.RecordingStream, v: _Loaded) -> None:
    """Algorithm 1's e per increment of every grown rollout, one named series in the variant's colour."""
    for r in v.rollouts:
        if not r.grown:
            continue
        entity = f"{v.root}/growth/{_part(r.case)}/{_part(r.label)}"
        name = f"{v.variant.name} {r.label}"
        rec.log(entity, rr.SeriesLines(colors=[v.colour], names=[name]), static=True)
        log_series(rec, entity, OPENING_TIMELINE, np.arange(len(r.errors)), r.errors)


def _contents(loaded: Sequence[_Loaded], sub: str) -> list[str]:
    """A view's contents: ``sub`` of every variant (rerun's queries have no wildcard inside a path)."""
    return [f"+ {v.root}/{sub}/**" for v in loaded]


def _rollout_views(loaded: Sequence[_Loaded], cases: Sequence[str]) -> list[rrb.View]:
    views = []
    for case in cases:
        eye = planar_eye([r.target for v in loaded for r in _drawn(v) if r.case == case])
        views.append(
            rrb.Spatial3DView(
                origin=ROOT,
                contents=_contents(loaded, f"rollouts/{_part(case)}"),
                name=f"{case}: rollouts of every variant (idmp bold, dmp light, target grey)",
                eye_controls=eye,
            )
        )
    return views


def _charted(loaded: Sequence[_Loaded], metrics: Sequence[str]) -> list[str]:
    methods = _trajectory_methods(loaded)
    return [
        m for m in metrics if any(r.metric == m and r.method in methods for v in loaded for r in v.scores)
    ]


def _grown_cases(loaded: Sequence[_Loaded]) -> list[str]:
    return list(dict.fromkeys(r.case for v in loaded for r in v.rollouts if r.grown))


def _grid(view: type, loaded: Sequence[_Loaded], tab: str, items: Sequence[str], title: str) -> rrb.Grid:
    """The tab ``tab``: one ``view`` per item, of every variant's ``<tab>/<item>`` entities."""
    views = [
        view(origin=ROOT, contents=_contents(loaded, f"{tab}/{_part(i)}"), name=title.format(i))
        for i in items
    ]
    return rrb.Grid(*views, name=tab)


def blueprint(loaded: Sequence[_Loaded], metrics: Sequence[str]) -> rrb.Blueprint:
    """Tabs ``rollouts``, ``scores``, ``growth`` (those with content) and ``summary``; opens on the
    first, the time panel on ``increment``."""
    tabs: list[rrb.Container | rrb.View] = []
    cases = [c for c in _cases(loaded) if any(r.case == c for v in loaded for r in _drawn(v))]
    if cases:
        tabs.append(rrb.Grid(*_rollout_views(loaded, cases), name="rollouts"))
    charted = _charted(loaded, metrics)
    if charted:
        tabs.append(
            _grid(
                rrb.BarChartView,
                loaded,
                "scores",
                charted,
                "{}: mean over cases, by method, one bar per variant",
            )
        )
    grown = _grown_cases(loaded)
    if grown:
        tabs.append(
            _grid(
                rrb.TimeSeriesView,
                loaded,
                "growth",
                grown,
                "{}: stop criterion e (m) per increment, one series per variant",
            )
        )
    tabs.append(rrb.TextDocumentView(origin=SUMMARY, name="summary"))
    return rrb.Blueprint(
        rrb.Tabs(*tabs, active_tab=0), rrb.TimePanel(timeline=OPENING_TIMELINE), collapse_panels=False
    )


def _legend(loaded: Sequence[_Loaded]) -> str:
    lines = ["| variant | colour (RGB) | run directory |", "|---|---|---|"]
    lines += [f"| {v.variant.name} | {v.colour} | {v.variant.run_dir} |" for v in loaded]
    return "\n".join(lines)


def write(
    path: Path,
    variants: Sequence[Variant],
    summary_md: str,
    name: str,
    metrics: Sequence[str] = CHARTED,
) -> Path:
    """Write ``path`` (``compare.rrd``) atomically: every variant's subtree and the blueprint.

    Parameters
    ----------
    path : Path
        Where to write; the recording id is this path.
    variants : sequence of Variant
        The variants, in the order of their colours (names unique).
    summary_md : str
        The Markdown summary (``compare.md``), logged as ``/summary``.
    name : str
        The recording's name in the viewer (``compare <sweep dir>``).
    metrics : sequence of str
        The metrics charted across variants.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        No variants, or two with one name.
    """
    if not variants:
        raise ValueError("no variants to compare")
    names = [v.name for v in variants]
    if len(set(names)) != len(names):
        raise ValueError(f"two variants share a name: {names}")
    loaded = [_load(v, i) for i, v in enumerate(variants)]
    metrics = list(dict.fromkeys(metrics))
    rec = rr.RecordingStream(APP_ID, recording_id=str(path))
    with artifacts.atomic_path(path) as tmp:
        # The file sink is attached first, so everything logged below is streamed into it.
        rec.save(os.fspath(tmp), default_blueprint=blueprint(loaded, metrics))
        rec.send_recording_name(name)
        for v in loaded:
            _record_rollouts(rec, v)
            _record_growth(rec, v)
        _record_scores(rec, loaded, metrics)
        doc = summary_md + "\n\n### variants\n\n" + _legend(loaded) + "\n"
        rec.log(SUMMARY, rr.TextDocument(doc, media_type="text/markdown"), static=True)
        rec.flush()
        rec.disconnect()  # finalises the file (footer and manifest)
    log.info("compare recording: %s (%d variants)", path, len(variants))
    return path


__all__ = [
    "COMPARE_RRD",
    "OPENING_TIMELINE",
    "ROOT",
    "SUMMARY",
    "Variant",
    "variant_colour",
    "write",
]
