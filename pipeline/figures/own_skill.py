"""One's own skill (``exp.report=skill``): the demonstration, the skill, and each controller's executed
path, in the demonstration's frame; beside it, how far each is from the demonstration over time.

The path is drawn on the two axes along which the demonstration extends most (a writing skill's plane,
whatever frame the device recorded it in), so nothing is drawn edge-on.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipeline.figures.common import DEMO, LEARNED, MM, save

#: The executed paths' colours, one per controller in the order given (neither the demonstration's blue
#: nor the skill's red).
CONTROLLER_COLOURS = ("tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:cyan", "tab:olive")
AXIS_NAMES = "xyz"
#: The deviation panel's floor: a rollout starts on its demonstration (0 mm), and a log axis would reach
#: down to rounding error; a micrometre is below anything a pen shows.
FLOOR_MM = 1e-3


def largest_axes(x: np.ndarray) -> tuple[int, int]:
    """The two coordinates along which ``x`` (T, d) extends most, in coordinate order."""
    x = np.asarray(x, dtype=float)
    if x.shape[1] < 2:
        return (0, 0)
    i, j = sorted(np.argsort(np.ptp(x, axis=0))[::-1][:2])
    return int(i), int(j)


def figure(
    t: np.ndarray,
    demo: np.ndarray,
    skill: np.ndarray,
    executed: Mapping[str, tuple[np.ndarray, np.ndarray]],
    path: Path,
    *,
    bound_mm: float | None = None,
    title: str = "",
) -> Path:
    """Write the figure of one skill.

    Parameters
    ----------
    t : ndarray, shape (T,)
        The demonstration's times (s).
    demo, skill : ndarray, shape (T, d)
        The demonstration and the skill's rollout on ``t`` (metres, the demonstration's frame).
    executed : mapping of str to (ndarray (T',), ndarray (T', d))
        Per controller: the times (s, on the demonstration's clock) and the pen path the simulated arm
        drove, already moved into the demonstration's frame.
    bound_mm : float, optional
        The fit's bound, drawn as a line in the deviation panel.
    """
    t, demo, skill = np.asarray(t, float), np.asarray(demo, float), np.asarray(skill, float)
    i, j = largest_axes(demo)
    fig, (ax, dev) = plt.subplots(1, 2, figsize=(10.0, 4.2), gridspec_kw={"width_ratios": [1.2, 1.0]})
    ax.plot(demo[:, i] * MM, demo[:, j] * MM, color=DEMO, lw=2.6, alpha=0.5, label="demonstration")
    ax.plot(skill[:, i] * MM, skill[:, j] * MM, color=LEARNED, lw=1.1, label="skill (IDMP)")
    ax.plot(*(demo[0, [i, j]] * MM), "o", color="k", ms=4, label="start")
    dev.plot(t, np.linalg.norm(skill - demo, axis=1) * MM, color=LEARNED, lw=1.1, label="skill", zorder=3)
    for k, (name, (te, x)) in enumerate(executed.items()):
        colour = CONTROLLER_COLOURS[k % len(CONTROLLER_COLOURS)]
        x = np.asarray(x, float)
        ax.plot(x[:, i] * MM, x[:, j] * MM, color=colour, lw=0.8, label=f"executed: {name}")
        # the demonstration at the executed samples' times: the deviation a user sees on paper
        on_t = np.column_stack([np.interp(te, t, demo[:, c]) for c in range(demo.shape[1])])
        dev.plot(te, np.linalg.norm(x - on_t, axis=1) * MM, color=colour, lw=0.8, label=name)
    if bound_mm is not None:
        dev.axhline(bound_mm, color="0.4", ls="--", lw=0.8, label=f"bound {bound_mm:g} mm")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{AXIS_NAMES[i]} (mm)", fontsize=8)
    ax.set_ylabel(f"{AXIS_NAMES[j]} (mm)", fontsize=8)
    ax.legend(fontsize=7)
    dev.set_yscale("log")
    dev.set_ylim(bottom=FLOOR_MM)
    dev.set_xlabel("time (s)", fontsize=8)
    dev.set_ylabel("distance from the demonstration (mm)", fontsize=8)
    dev.legend(fontsize=7)
    for a in (ax, dev):
        a.tick_params(labelsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return save(fig, path)
