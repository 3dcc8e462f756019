"""Experiment 1 over every shape: the distribution of each method's MSE, one panel per kernel count."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipeline.figures.common import save


def figure(mse: Mapping[int, Mapping[str, Sequence[float]]], path: Path, title: str = "") -> Path:
    """``mse[n][method]``: the MSE (mm^2) of ``method`` on every shape with ``n`` kernels.

    Box plots on a log axis with the median printed above each box: the paper reports one shape,
    the medians over the 30 LASA shapes say whether its ordering is typical.
    """
    counts = sorted(mse)
    width = max(6.0, 0.55 * max(len(m) for m in mse.values()) + 1.5)
    fig, axes = plt.subplots(len(counts), 1, figsize=(width, 3.4 * len(counts)), squeeze=False)
    for ax, n in zip(axes[:, 0], counts):
        methods = list(mse[n])
        data = [np.asarray(mse[n][m], float) for m in methods]
        ax.boxplot(data, showfliers=True, flierprops={"markersize": 2})
        ax.set_yscale("log")
        ax.set_xticks(range(1, len(methods) + 1), methods, rotation=60, ha="right", fontsize=7)
        for k, d in enumerate(data, start=1):
            ax.annotate(
                f"{np.median(d):.2g}",
                (k, np.median(d)),
                textcoords="offset points",
                xytext=(0, 4),
                ha="center",
                fontsize=6,
            )
        ax.set_title(f"n = {n} kernels ({len(data[0])} shapes)", fontsize=8)
        ax.set_ylabel("MSE (mm²)", fontsize=7)
        ax.tick_params(axis="y", labelsize=6)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return save(fig, path)
