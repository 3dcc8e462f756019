"""Experiment 3, the paper's Figures 8c and 8d: each grown skill generalised to the nine targets by g.

One row per skill, top view (x-y) and side view (x-z); green: the skill towards its demonstrated goal,
red: the generalised plans; the obstacle of the skill's height as boxes, the targets as crosses.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipeline.figures.common import LEARNED, MM, draw_boxes, save
from pipeline.geometry.obstacle import Box


def figure(
    skills: Mapping[str, tuple[np.ndarray, np.ndarray, Sequence[Box]]],
    targets: np.ndarray,
    path: Path,
    notes: Mapping[str, str] | None = None,
    executed: Mapping[str, Sequence[np.ndarray]] | None = None,
) -> Path:
    """``skills[name] = (learned (T, 3), plans (9, T, 3), boxes)``; ``targets`` (9, 3); ``executed[name]``:
    the pen paths the simulated arm drove along the plans (black dotted), when the simulation ran."""
    names = list(skills)
    fig, axes = plt.subplots(len(names), 2, figsize=(10, 3.6 * len(names)), squeeze=False)
    g = np.asarray(targets) * MM
    for row, name in zip(axes, names):
        learned, plans, boxes = skills[name]
        for ax, (i, j), view in ((row[0], (0, 1), "top view x-y"), (row[1], (0, 2), "side view x-z")):
            draw_boxes(ax, boxes, (i, j))
            for k, p in enumerate(np.asarray(plans) * MM):
                ax.plot(p[:, i], p[:, j], color=LEARNED, lw=0.8, label="generalised (g)" if k == 0 else None)
            for k, x in enumerate((executed or {}).get(name, [])):
                x = np.asarray(x) * MM
                ax.plot(
                    x[:, i], x[:, j], color="k", lw=0.6, ls=":", label="executed (sim)" if k == 0 else None
                )
            ax.plot(
                np.asarray(learned)[:, i] * MM,
                np.asarray(learned)[:, j] * MM,
                color="tab:green",
                lw=2.0,
                label="learned skill",
            )
            ax.plot(g[:, i], g[:, j], "kx", ms=4, label="targets")
            ax.set_xlabel(f"{'xyz'[i]} (mm)", fontsize=8)
            ax.set_ylabel(f"{'xyz'[j]} (mm)", fontsize=8)
            ax.set_aspect("equal", adjustable="datalim")
            ax.tick_params(labelsize=7)
            title = f"{name}: {view}"
            if notes and name in notes and j == 2:
                title += f"\n{notes[name]}"
            ax.set_title(title, fontsize=8)
        row[0].legend(fontsize=6, loc="lower left")
    fig.tight_layout()
    return save(fig, path)
