"""What every figure shares: the Agg backend, one way to save, the obstacle drawn as boxes."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: the pipeline runs in CI and on cluster nodes without a display

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from pipeline.geometry.obstacle import Box  # noqa: E402
from pipeline.runtime import artifacts  # noqa: E402

MM = 1e3
#: Colours of the paper's figures: demonstration blue, learned skill red.
DEMO = "tab:blue"
LEARNED = "tab:red"


def save(fig: Figure, path: Path, dpi: int = 110) -> Path:
    """Write ``fig`` as PNG atomically (a reader never sees half a file) and close it."""
    path = Path(path)
    out = artifacts.write_with(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi, bbox_inches="tight"))
    plt.close(fig)
    return out


def draw_boxes(
    ax,
    boxes: Sequence[Box],
    axes: tuple[int, int],
    color: str = "0.6",
    alpha: float = 0.5,
    label: str | None = None,
) -> None:
    """The boxes projected on the plane of coordinates ``axes`` (0 x, 1 y, 2 z), in millimetres."""
    i, j = axes
    for k, b in enumerate(boxes):
        ax.add_patch(
            Rectangle(
                (b.lo[i] * MM, b.lo[j] * MM),
                (b.hi[i] - b.lo[i]) * MM,
                (b.hi[j] - b.lo[j]) * MM,
                facecolor=color,
                edgecolor="0.3",
                alpha=alpha,
                lw=0.6,
                label=label if k == 0 else None,
            )
        )
