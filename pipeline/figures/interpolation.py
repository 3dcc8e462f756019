"""Experiment 2: the transformation between two styles by (30), the shapes side by side over alpha."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipeline.figures.common import MM, save


def figure(
    blends: Mapping[tuple[str, str], Sequence[tuple[float, np.ndarray]]],
    path: Path,
    labels: Mapping[tuple[str, str], str] | None = None,
) -> Path:
    """``blends[(a, b)]``: (alpha, rollout (T, d)) for alpha from 0 (style a) to 1 (style b);
    one row per pair."""
    pairs = list(blends)
    n = max(len(v) for v in blends.values())
    fig, axes = plt.subplots(len(pairs), 1, figsize=(1.25 * n, 1.6 * len(pairs)), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for ax, pair in zip(axes[:, 0], pairs):
        rows = sorted(blends[pair], key=lambda r: r[0])
        ys = [np.asarray(y)[:, :2] * MM for _, y in rows]
        size = max(float(np.max(np.ptp(y, axis=0))) for y in ys)
        for k, ((alpha, _), y) in enumerate(zip(rows, ys)):
            centred = y - (y.min(axis=0) + y.max(axis=0)) / 2
            ax.plot(
                centred[:, 0] + 1.2 * size * k,
                centred[:, 1],
                color=cmap(alpha),
                lw=1.6 if alpha in (0.0, 1.0) else 0.9,
            )
            ax.text(1.2 * size * k, -0.7 * size, f"α={alpha:.1f}", ha="center", fontsize=6)
        ax.set_aspect("equal")
        ax.axis("off")
        title = f"{pair[0]} → {pair[1]} by (30)"
        if labels and pair in labels:
            title += f"   ({labels[pair]})"
        ax.set_title(title, fontsize=8, loc="left")
    fig.tight_layout()
    return save(fig, path)
