"""Experiment 3, the paper's Figure 8 (a, b): the 1-block skill, and every increment to the 2- and
3-block skills.

Side view (x-z) with the obstacle of every height drawn as boxes; transition states m = 1..M-1 are thin
lines whose colour runs from the 1-block skill's red to the grown skill's colour.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipeline.figures.common import LEARNED, MM, draw_boxes, save
from pipeline.figures.styles import _blend
from pipeline.geometry.obstacle import Box

GROWN_COLOURS = ("darkgreen", "darkblue", "purple", "darkorange")


def figure(
    demos: Sequence[np.ndarray],
    base: np.ndarray,
    histories: Mapping[str, np.ndarray],
    boxes: Mapping[int, Sequence[Box]],
    path: Path,
) -> Path:
    """``demos``: the 1-block demonstrations (T, 3); ``base``: the DMP learned from them;
    ``histories[name]`` (M + 1, T, 3): every transition state towards skill ``name``;
    ``boxes[h]``: the obstacle ``h`` cubes high."""
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    shades = {h: 0.85 - 0.2 * k for k, h in enumerate(sorted(boxes, reverse=True))}
    for ax in (ax_a, ax_b):
        for h in sorted(boxes, reverse=True):  # tallest first, so the lower stacks stay visible
            draw_boxes(ax, boxes[h], (0, 2), color=str(shades[h]), alpha=0.6)
        ax.set_xlabel("x (mm)", fontsize=8)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
    for k, d in enumerate(demos):
        ax_a.plot(
            np.asarray(d)[:, 0] * MM,
            np.asarray(d)[:, 2] * MM,
            color="0.55",
            lw=0.8,
            label="demonstrations" if k == 0 else None,
        )
    b = np.asarray(base) * MM
    for ax in (ax_a, ax_b):
        ax.plot(b[:, 0], b[:, 2], color=LEARNED, lw=2.0, label="DMP (1 block)")
    for k, (name, history) in enumerate(histories.items()):
        colour = GROWN_COLOURS[k % len(GROWN_COLOURS)]
        history = np.asarray(history) * MM
        M = len(history) - 1
        for m in range(1, M):
            ax_b.plot(
                history[m][:, 0], history[m][:, 2], color=_blend(LEARNED, colour, m / M), lw=0.5, alpha=0.8
            )
        ax_b.plot(history[M][:, 0], history[M][:, 2], color=colour, lw=2.0, label=f"IDMP {name} (M={M})")
    ax_a.set_ylabel("z (mm)", fontsize=8)
    ax_a.set_title("(a) 1-block demonstrations and the DMP", fontsize=9)
    ax_b.set_title("(b) every increment to the 2- and 3-block skills", fontsize=9)
    for ax in (ax_a, ax_b):
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return save(fig, path)
