"""The figure of ``python -m pipeline.tools.inspect_logs``: one recording and the demonstrations cut from
it."""

from __future__ import annotations

from pathlib import Path

from pipeline.figures.common import plt, save
from pipeline.logs.haptic_log import HapticLog
from pipeline.processing.segment import Demonstration


def log_overview(hlog: HapticLog, demos: list[Demonstration], path: Path) -> Path:
    """Position over time with the demonstrations shaded and the button, and the path from above."""
    fig, (ax_t, ax_xy) = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [2.2, 1]})
    mm = hlog.position * 1e3
    for j, name in enumerate("xyz"):
        ax_t.plot(hlog.t, mm[:, j], lw=0.8, label=f"{name} (mm)")
    for d in demos:
        ax_t.axvspan(d.t[0], d.t[-1], color="tab:green", alpha=0.15, lw=0)
        ax_t.text(d.t[0], ax_t.get_ylim()[1], f" {d.index}", va="top", fontsize=8)
    if len(hlog.button_t):
        # the button is on the log clock; drawn on the samples' clock through the measured offset
        shift = 0.0 if hlog.log_t is None else (hlog.log_origin_ns - hlog.time_origin_ns) * 1e-9
        shift += 0.0 if hlog.log_t is None else hlog.clock_offset_s
        ax_b = ax_t.twinx()
        ax_b.step(hlog.button_t + shift, hlog.button_pressed.astype(float), "k", lw=0.6, where="post")
        ax_b.set_ylim(-0.1, 4)
        ax_b.set_yticks([0, 1], ["up", "pressed"])
    ax_t.set_xlabel("time (s)")
    ax_t.set_ylabel("pen tip (mm)")
    ax_t.legend(loc="upper right", fontsize=8)
    ax_t.set_title(f"{Path(hlog.path).name}: {len(demos)} demonstration(s) shaded")
    ax_xy.plot(mm[:, 0], mm[:, 1], color="0.75", lw=0.6)
    for d in demos:
        ax_xy.plot(d.position[:, 0] * 1e3, d.position[:, 1] * 1e3, lw=1.0, label=str(d.index))
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set_xlabel("x (mm)")
    ax_xy.set_ylabel("y (mm)")
    ax_xy.set_title("from above")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return save(fig, path)
