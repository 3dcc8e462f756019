"""A stored skill's history: Algorithm 1's error per increment across its versions, and per version
its controller network's size and the first second's tracking error."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipeline.figures.common import save

MARKERS = "os^Dv<>pPX*h"


@dataclass(frozen=True)
class Segment:
    """The increments one version grew: e (metres) at the global increments ``m``."""

    label: str
    m: np.ndarray
    e: np.ndarray


def figure(
    segments: Sequence[Segment],
    versions: Sequence[str],
    centres: Sequence[float | None],
    first_second_mm: Sequence[float | None],
    path: Path,
    title: str = "",
) -> Path:
    """Two panels: e per increment (one colour and marker per version) and the per-version sizes.

    Parameters
    ----------
    segments : sequence of Segment
        One per version that grew increments, in version order; a version continuing its parent's
        growth starts where the parent's increments end, so the versions share one increment axis.
    versions : sequence of str
        Labels of every version (``v1``, ``v2``, ...), the second panel's axis.
    centres, first_second_mm : sequences like ``versions``
        The network's number of centres and the first second's tracking error (mm); None: unknown.
    path : Path
        The PNG to write.
    """
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.4), gridspec_kw={"width_ratios": [3, 2]})
    for i, seg in enumerate(segments):
        colour = f"C{i % 10}"
        ax.plot(seg.m, seg.e, color=colour, marker=MARKERS[i % len(MARKERS)], ms=3, lw=1.2, label=seg.label)
        if i:  # where a version took over the growth
            ax.axvline(seg.m[0] - 0.5, color=colour, ls=":", lw=0.8)
    if segments and all(np.all(np.asarray(s.e) > 0) for s in segments):
        ax.set_yscale("log")
    if segments:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no increments grown yet", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("increment m (over all versions)", fontsize=8)
    ax.set_ylabel("e = Σ|x − x^N| (m)", fontsize=8)
    ax.set_title("Algorithm 1's error per increment", fontsize=9)

    x = np.arange(len(versions))
    n = np.array([np.nan if c is None else float(c) for c in centres])
    bx.bar(x, np.nan_to_num(n), color="0.75", label="network centres")
    bx.set_xticks(x, list(versions))
    bx.set_ylabel("network centres", fontsize=8)
    err = np.array([np.nan if v is None else float(v) for v in first_second_mm])
    if np.isfinite(err).any():
        tx = bx.twinx()
        tx.plot(x, err, color="tab:red", marker="o", ms=4, label="first-second error")
        tx.set_ylabel("first-second tracking error (mm)", fontsize=8, color="tab:red")
        tx.tick_params(labelsize=7)
    if not np.isfinite(n).any():
        bx.text(0.5, 0.5, "no network stored", ha="center", va="center", transform=bx.transAxes, fontsize=8)
    bx.set_title("incremental_nn per version", fontsize=9)
    for a in (ax, bx):
        a.tick_params(which="both", labelsize=7)  # "both": a log axis labels minor ticks too
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save(fig, path)
