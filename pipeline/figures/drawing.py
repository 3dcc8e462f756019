"""Experiment 2, the paper's Figure 5b: the learned letters drawn by the simulated arm on the writing
plane."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipeline.figures.common import LEARNED, MM, save


def figure(
    plans: Mapping[str, np.ndarray], executed: Mapping[str, np.ndarray], path: Path, note: str = ""
) -> Path:
    """``plans[s]`` (T, 3): the skill's planned pen path; ``executed[s]`` (T', 3): the pen path the
    simulated arm drew (absent styles are drawn as plan only).  x-y of the plane, millimetres."""
    names = list(plans)
    fig, axes = plt.subplots(1, len(names), figsize=(2.4 * len(names), 2.8), squeeze=False)
    for ax, name in zip(axes[0], names):
        plan = np.asarray(plans[name]) * MM
        ax.plot(plan[:, 0], plan[:, 1], color="0.5", lw=2.4, alpha=0.6, label="plan")
        if name in executed:
            x = np.asarray(executed[name]) * MM
            ax.plot(x[:, 0], x[:, 1], color=LEARNED, lw=0.9, label="drawn")
        ax.set_title(name, fontsize=9)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=6)
    axes[0][0].legend(fontsize=6)
    fig.suptitle(note or "learned letters on the writing plane (mm)", fontsize=8)
    fig.tight_layout()
    return save(fig, path)
