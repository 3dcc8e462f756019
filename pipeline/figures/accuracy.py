"""Experiment 1, the paper's Figure 3: one demonstration against each method, one row per kernel count."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipeline.figures.common import DEMO, LEARNED, MM, save

#: (method, rollout (T, d) in metres, MSE in mm^2)
Panel = tuple[str, np.ndarray, float]


def figure(
    demos: Mapping[int, np.ndarray], panels: Mapping[int, Sequence[Panel]], path: Path, title: str = ""
) -> Path:
    """Rows: kernel counts (``demos`` and ``panels`` keyed by n); columns: the methods of that row.

    Each panel draws the demonstration (blue) and the method's rollout (red) in the x-y plane, in mm,
    with the method's MSE in its title, as Figure 3 (a)-(f) does for DMP, DMP+ and IDMP.
    """
    counts = sorted(panels)
    cols = max(len(panels[n]) for n in counts)
    fig, axes = plt.subplots(len(counts), cols, figsize=(2.6 * cols, 2.6 * len(counts)), squeeze=False)
    for r, n in enumerate(counts):
        demo = np.asarray(demos[n]) * MM
        for c in range(cols):
            ax = axes[r][c]
            if c >= len(panels[n]):
                ax.axis("off")
                continue
            method, y, mse = panels[n][c]
            y = np.asarray(y) * MM
            ax.plot(demo[:, 0], demo[:, 1], color=DEMO, lw=2.2, alpha=0.6, label="demonstration")
            ax.plot(y[:, 0], y[:, 1], color=LEARNED, lw=1.0, label=method)
            ax.set_title(f"{method}, n={n}\nMSE {mse:.3g} mm²", fontsize=8)
            ax.set_aspect("equal", adjustable="datalim")
            ax.tick_params(labelsize=6)
        axes[r][0].set_ylabel("y (mm)", fontsize=7)
    axes[0][0].legend(fontsize=6, loc="best")
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return save(fig, path)
