"""Experiment 2, the paper's Figure 6: from 'a' in the centre to each style in a corner.

The shape at every ``every``-th increment is drawn on the line from the centre to the style's corner,
so the shapes near the centre are the ones still close to 'a'; the target demonstration is drawn in
black over the last (grown) shape at the corner.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import to_rgb

from pipeline.figures.common import LEARNED, MM, save

STYLE_COLOURS = ("tab:green", "tab:blue", "tab:purple", "tab:orange", "tab:cyan", "tab:brown")


def _blend(c0: str, c1: str, u: float) -> tuple[float, float, float]:
    a, b = np.asarray(to_rgb(c0)), np.asarray(to_rgb(c1))
    return tuple((1 - u) * a + u * b)


def figure(
    base: np.ndarray,
    targets: Mapping[str, np.ndarray],
    histories: Mapping[str, np.ndarray],
    path: Path,
    every: int = 5,
    labels: Mapping[str, str] | None = None,
    base_name: str = "a",
) -> Path:
    """``base`` (T, d): the initial skill; ``targets[s]`` (T, d): style s's demonstration;
    ``histories[s]`` (M + 1, T, d): the rollout of every transition state m = 0..M towards s."""
    base = np.asarray(base)[:, :2] * MM
    lo, hi = base.min(axis=0), base.max(axis=0)
    paths = [np.asarray(h)[..., :2].reshape(-1, 2) * MM for h in histories.values()] + [
        np.asarray(t)[:, :2] * MM for t in targets.values()
    ]
    allpts = np.vstack([base, *paths])
    size = float(np.max(allpts.max(axis=0) - allpts.min(axis=0)))
    centre = (lo + hi) / 2
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    ax.plot(*(base - centre).T, color=LEARNED, lw=2.0)
    ax.add_patch(
        plt.Rectangle((-0.6 * size, -0.6 * size), 1.2 * size, 1.2 * size, fill=False, ec=LEARNED, lw=1.5)
    )
    ax.text(0, 0.65 * size, base_name, color=LEARNED, ha="center", fontsize=10)
    names = list(histories)
    for k, name in enumerate(names):
        history = np.asarray(histories[name])[..., :2] * MM
        M = len(history) - 1
        shown = list(range(every, M, every)) + [M] if M >= 1 else [0]
        angle = (
            np.deg2rad(135.0 - 90.0 * k) if len(names) <= 4 else np.deg2rad(135.0 - 360.0 * k / len(names))
        )
        direction = np.array([np.cos(angle), np.sin(angle)])
        reach = 1.3 * size * len(shown)  # neighbouring shapes about one cell apart along the diagonal
        colour = STYLE_COLOURS[k % len(STYLE_COLOURS)]
        for j, m in enumerate(shown, start=1):
            offset = direction * reach * j / len(shown)
            last = m == M
            ax.plot(
                *(history[m] - centre + offset).T,
                color=_blend(LEARNED, colour, m / max(M, 1)),
                lw=2.0 if last else 0.9,
            )
            ax.text(*(offset + np.array([0.0, -0.62 * size])), f"m={m}", fontsize=6, ha="center", color="0.3")
            if last:
                target = np.asarray(targets[name])[:, :2] * MM
                ax.plot(*(target - centre + offset).T, color="k", lw=0.8, ls="--")
                ax.add_patch(
                    plt.Rectangle(
                        tuple(offset - 0.6 * size), 1.2 * size, 1.2 * size, fill=False, ec="k", lw=1.2
                    )
                )
                text = name if labels is None or name not in labels else f"{name}: {labels[name]}"
                ax.text(offset[0], offset[1] + 0.65 * size, text, ha="center", fontsize=9)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(
        f"IDMP from '{base_name}' (red) to {len(names)} styles: every {every}th increment; "
        "black dashed: target",
        fontsize=9,
    )
    fig.tight_layout()
    return save(fig, path)
