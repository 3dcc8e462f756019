"""Algorithm 1's stop criterion per increment (e = sum |x - x^N|, or the RMS or max deviation), one line
per grown skill."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from idmp import StopCriterion
from pipeline.figures.common import save

#: Above this many curves the legend would hide the plot; the lines stay, the labels go.
MAX_LABELLED = 10


def figure(
    errors: Mapping[str, np.ndarray],
    path: Path,
    title: str = "",
    criterion: StopCriterion = StopCriterion.sum,
) -> Path:
    """``errors[name]``: the stop criterion (metres; ``criterion``'s) at m = 0..M."""
    fig, ax = plt.subplots(figsize=(5.0, 3.2))
    many = len(errors) > MAX_LABELLED
    for name, e in errors.items():
        e = np.asarray(e, float)
        ax.plot(
            np.arange(len(e)),
            e,
            lw=0.7 if many else 1.2,
            alpha=0.5 if many else 1.0,
            label=None if many else name,
        )
    ax.set_yscale("log")
    ax.set_xlabel("increment m", fontsize=8)
    ax.set_ylabel(f"{criterion.symbol} (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    if not many:
        ax.legend(fontsize=7)
    ax.set_title(title or f"growth of {len(errors)} skill(s)", fontsize=9)
    fig.tight_layout()
    return save(fig, path)
