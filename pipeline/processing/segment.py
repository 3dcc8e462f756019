"""Split a haptic log into demonstrations.

Two rules:

* **By button** (the default when the log has button events): a demonstration is every pose
  sample with ``press_t <= t <= release_t`` of one press/release pair.  Repeated presses without a
  release in between (a bouncing switch) extend the same demonstration; a release with no press
  before it is ignored; a press never released is an error.
* **By motion onset** (no button topic, or ``use_button=False``): the speed of a lightly smoothed
  position (moving average over ``smooth_s``) switches a recording on above ``onset_speed`` and
  off below ``hysteresis * onset_speed`` (hysteresis, so noise near the threshold does not chatter);
  pauses shorter than ``min_pause_s`` are bridged and bursts shorter than ``min_burst_s`` dropped
  (debounce); each segment is padded by ``pad_s`` of the surrounding rest so that ``align`` sees
  where the motion starts and stops.  Non-finite samples (NaN/inf) are left out of the speed, so one of
  them cannot hide the motion after it; they stay in the demonstration they fall in, for ``align`` to
  refuse or drop (``align.drop_nonfinite``) naming the sample and its time.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import uniform_filter1d

from pipeline.logs.haptic_log import HapticLog
from pipeline.runtime.errors import DataError

__all__ = ["Demonstration", "segment", "button_intervals", "onset_intervals"]


@dataclass
class Demonstration:
    """One demonstration cut from a log: samples as recorded, not yet cleaned.

    ``t`` is in seconds on the log's clock (not shifted to 0); ``position`` in metres;
    ``force`` (newtons) or None; ``orientation`` the pen's unit quaternions ``(x, y, z, w)`` when the
    log has them, else None.
    """

    source: str
    index: int
    t: np.ndarray
    position: np.ndarray
    force: np.ndarray | None
    orientation: np.ndarray | None = None


def button_intervals(log: HapticLog) -> list[tuple[float, float]]:
    """(press, release) times of the log's button, in order, on the log clock (``log.segment_t``).

    A press never released in a log read only in part (``log.broken``: a salvaged truncation) is
    the demonstration the cut interrupted: it is dropped with a warning naming it, and the complete
    demonstrations before it are kept.

    Raises
    ------
    DataError
        A press that is never released in a whole log.
    """
    order = np.argsort(log.button_t, kind="stable")
    out: list[tuple[float, float]] = []
    start: float | None = None
    for t, pressed in zip(log.button_t[order], log.button_pressed[order]):
        if pressed and start is None:
            start = float(t)
        elif not pressed and start is not None:
            out.append((start, float(t)))
            start = None
    if start is not None and log.broken is not None:
        warnings.warn(
            f"{log.path}: the demonstration pressed at t = {start:.3f} s (log clock) is cut by the "
            f"break ({log.broken}); dropped it, kept the {len(out)} complete one(s) before it",
            stacklevel=3,
        )
    elif start is not None:
        raise DataError(
            f"{log.path}: button pressed at t = {start:.3f} s and never released "
            f"(the log ends at t = {float(np.max(log.segment_t)) if len(log.t) else 0.0:.3f} s); "
            "expected a release event"
        )
    return out


def onset_intervals(
    t: np.ndarray,
    position: np.ndarray,
    *,
    onset_speed: float,
    hysteresis: float = 0.5,
    smooth_s: float = 0.02,
    min_pause_s: float = 0.25,
    min_burst_s: float = 0.1,
    pad_s: float = 0.05,
) -> list[tuple[float, float]]:
    """Intervals of motion by speed with hysteresis and debounce (see the module docstring)."""
    t, position = np.asarray(t, float), np.asarray(position, float)
    # The moving average carries a running sum: one NaN would make every later speed NaN, and so
    # end the recording's motion there (the demonstrations after it lost without a word).
    finite = np.isfinite(t) & np.all(np.isfinite(position), axis=1)
    if not finite.all():
        t, position = t[finite], position[finite]
    if len(t) < 3:
        return []
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        return []
    win = max(1, int(round(smooth_s / dt)))
    x = uniform_filter1d(np.asarray(position, float), size=win, axis=0, mode="nearest")
    # per-sample differences over the nominal period: a duplicated stamp (dt = 0) must not
    # make an infinite speed, and the rule only needs the speed to within a few percent
    speed = np.linalg.norm(np.gradient(x, axis=0), axis=1) / dt
    on = np.zeros(len(t), bool)
    state = False
    low = hysteresis * onset_speed
    for i, v in enumerate(speed):  # a state machine: hysteresis needs the previous state
        state = v > onset_speed if not state else v >= low
        on[i] = state
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(np.int8), [0]])))
    runs = [(t[a], t[b - 1]) for a, b in zip(edges[::2], edges[1::2])]
    merged: list[list[float]] = []
    for a, b in runs:
        if merged and a - merged[-1][1] < min_pause_s:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    return [(max(a - pad_s, t[0]), min(b + pad_s, t[-1])) for a, b in merged if b - a >= min_burst_s]


def _nonfinite_note(log: HapticLog) -> str:
    """``; N of M position samples are non-finite, ...`` when some are (a device fault can leave no
    finite motion to find), else ``""``."""
    bad = ~np.all(np.isfinite(np.asarray(log.position, float)), axis=1) if len(log.t) else np.zeros(0, bool)
    if not bad.any():
        return ""
    i = int(np.flatnonzero(bad)[0])
    return (
        f"; {int(bad.sum())} of {len(bad)} position samples are non-finite "
        f"(the first is sample {i} of the log, at t = {float(log.t[i]):.6f} s)"
    )


def segment(
    log: HapticLog,
    *,
    min_samples: int,
    use_button: bool = True,
    onset_speed: float = 0.005,
    **onset_kw: float,
) -> list[Demonstration]:
    """Cut a log into demonstrations (by button, else by motion onset).

    Parameters
    ----------
    log : HapticLog
    min_samples : int
        A demonstration with fewer pose samples is an error.
    use_button : bool
        Use the button when the log has button events; otherwise (or with False) motion onset.
    onset_speed : float
        m/s; the onset threshold.
    **onset_kw
        ``hysteresis``, ``smooth_s``, ``min_pause_s``, ``min_burst_s``, ``pad_s`` of :func:`onset_intervals`.

    Raises
    ------
    DataError
        No demonstration found, a demonstration shorter than ``min_samples``, a button never released.
    """
    by_button = use_button and len(log.button_t) > 0
    if by_button:
        intervals = button_intervals(log)
        how = "button press/release"
        clock = log.segment_t  # the button's clock: never compare it with the device's stamps
    else:
        intervals = onset_intervals(log.t, log.position, onset_speed=onset_speed, **onset_kw)
        how = f"motion onset (speed > {onset_speed} m/s)"
        clock = log.t
    if not intervals:
        raise DataError(
            f"{log.path}: no demonstration found by {how}{_nonfinite_note(log)} "
            f"(python -m pipeline.tools.inspect_logs {log.path} shows the log)"
        )
    demos = []
    for k, (a, b) in enumerate(intervals):
        sel = (clock >= a) & (clock <= b)
        n = int(sel.sum())
        if n < min_samples:
            raise DataError(
                f"{log.path}: demonstration {k} (t = {a:.3f} .. {b:.3f} s, by {how}) has {n} samples; "
                f"expected at least min_samples = {min_samples} (idmp-inspect {log.path} shows what is cut)"
            )
        demos.append(
            Demonstration(
                source=log.path,
                index=k,
                t=log.t[sel].copy(),
                position=log.position[sel].copy(),
                force=None if log.force is None else log.force[sel].copy(),
                orientation=None if log.orientation is None else log.orientation[sel].copy(),
            )
        )
    return demos
