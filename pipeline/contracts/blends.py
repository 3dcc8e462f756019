"""Artifact of ``grow_idmp`` for a multi-style skill: blends of consecutive styles by (30).

``interpolations.npz``: :class:`Blend` records, style ``a`` (alpha 0) to style ``b`` (alpha 1), each
rolled out on ``a``'s time grid with the blended start, goal and duration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.runtime import artifacts

INTERPOLATIONS = "interpolations.npz"


@dataclass(kw_only=True)
class Blend:
    a: str
    b: str
    alpha: float
    y: np.ndarray


def save(out: Path, blends: Sequence[Blend]) -> Path:
    return artifacts.save_records(out / INTERPOLATIONS, [artifacts.record_of(b) for b in blends])


def load(stage_dir: Path) -> list[Blend]:
    """The blends, or [] when the skill has a single style."""
    path = stage_dir / INTERPOLATIONS
    if not path.exists():
        return []
    return [artifacts.from_record(Blend, r) for r in artifacts.load_records(path)]


def pair_case(a: str, b: str) -> str:
    """The case under which ``scores.csv`` holds a style pair's interpolation check."""
    return f"{a}-{b}"


def by_pair(blends: Sequence[Blend]) -> dict[tuple[str, str], list[Blend]]:
    """The blends of each style pair, by alpha."""
    pairs: dict[tuple[str, str], list[Blend]] = {}
    for b in blends:
        pairs.setdefault((b.a, b.b), []).append(b)
    return {k: sorted(v, key=lambda b: float(b.alpha)) for k, v in pairs.items()}
