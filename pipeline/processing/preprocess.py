"""The mathematics of the ``align`` stage: from a raw demonstration to a clean uniform trajectory.

:func:`align` does, in this order (each step recorded in ``AlignedDemo.report``):

1. **Non-finite samples** (NaN/inf in ``t`` or position) are refused, or dropped with
   ``drop_nonfinite``.
2. **Time order.**  A sample whose stamp is below the latest stamp so far is "backwards": refused,
   or dropped with ``drop_backwards``.  A sample whose stamp equals the latest so far is a
   duplicated stamp (a driver re-publishing): always dropped, first copy kept.
3. **Gaps.**  An interval longer than ``max_gap`` is refused; shorter holes (dropped samples) are
   filled in step 4.  ``gaps_filled`` counts intervals above 1.5 nominal periods.
4. **Uniform intermediate grid** at the median sample period, by a C2 cubic spline through the
   samples (exact at the samples; fills the small holes smoothly).
5. **Zero-phase low-pass**: Butterworth (``filter_order``, ``cutoff_hz``) as second-order
   sections, run forwards and backwards (``scipy.signal.sosfiltfilt``), so it delays nothing; the
   idle time still on both ends absorbs the edge transients before it is trimmed.  Skipped (and
   reported) when the cutoff is not below Nyquist.
6. **Idle trim**: cut the waiting at both ends, never the slow approach to a rest
   (:func:`rest_start`).  The final rest is the longest tail of the filtered grid that lies within
   ``rest_tol`` of its own mean ``p`` (leaving out the last ``1 / (2 cutoff_hz)`` seconds, where
   the filter converges to the last raw sample); the demonstration is kept up to the first point
   of that tail that comes as close to ``p`` as the median point of the rest does -- so the goal
   ``x[-1]`` lies within the filtered sensor noise of the rest position, and a slow final approach
   (below ``idle_speed`` but still moving) is kept.  The head is trimmed the same way, mirrored.
   A demonstration with no motion faster than ``idle_speed`` is refused.  ``trim="speed"`` is the
   rule before it (results as before, bit for bit): keep from the first to the last grid point whose
   filtered speed exceeds ``idle_speed`` -- which cuts a slow approach and moves the goal (on the
   committed logs by up to 1 mm).
7. **Resample** the trimmed span onto ``n_samples`` uniform points (``auto``:
   :data:`SAMPLES_PER_SECOND` per second of the span, at least :data:`MIN_SAMPLES`; the same spline
   through the filtered grid), time shifted to start at 0; ``report["t_start"]`` is where it started on the
   log's clock.
8. **Derivatives.**  ``derivative="savgol"`` (default): Savitzky-Golay ``deriv=1, 2``
   (``savgol_window`` points, ``savgol_order``) on the final grid -- a local polynomial fit, so
   velocity and acceleration come from the same least-squares polynomial and residual noise is
   not amplified twice, which matters for the DMP target ``f_tar`` built from ``xdd``.
   ``derivative="spline"``: first and second derivatives of the cubic spline that gives ``x``,
   exactly consistent with ``x`` but with a piecewise-linear (noisier) acceleration.

:func:`align_styles` then maps several demonstrations to a common start and goal.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import butter, savgol_filter, sosfiltfilt

from pipeline.processing.segment import Demonstration
from pipeline.runtime.errors import DataError
from pipeline.runtime.ranges import at_least, integer, odd, one_of, or_value, positive, ranged

__all__ = [
    "AUTO_SAMPLES",
    "DERIVATIVES",
    "MIN_SAMPLES",
    "SAMPLES_PER_SECOND",
    "TRIMS",
    "AlignParams",
    "AlignedDemo",
    "align",
    "align_styles",
    "rest_start",
    "rotation_between",
]

#: The ways :func:`align` differentiates (``AlignParams.derivative``; module docstring, step 8).
DERIVATIVES = ("savgol", "spline")
#: The idle-trim rules of :func:`align` (``AlignParams.trim``; module docstring, step 6).
TRIMS = ("rest", "speed")
#: The ``n_samples`` that sizes the grid by the demonstration's duration (:func:`samples_for`).
AUTO_SAMPLES = "auto"
#: Grid points per second of an ``n_samples=auto`` grid: a hand's fastest strokes (~5 Hz) get 20 each.
SAMPLES_PER_SECOND = 100.0
#: The fewest points of an ``n_samples=auto`` grid: the paper's 1000.
MIN_SAMPLES = 1000


@dataclass
class AlignParams:
    """Parameters of :func:`align` (the ``conf/align`` fields).

    Attributes
    ----------
    drop_nonfinite : bool
        Drop NaN/inf samples instead of refusing the demonstration. Default False.
    drop_backwards : bool
        Drop samples whose stamp goes backwards instead of refusing. Default False.
    max_gap : float
        Longest hole between samples that is interpolated, seconds. Default 0.05.
    cutoff_hz : float
        Low-pass cutoff, Hz. Default 20 (hand motion lives below ~10 Hz; tremor 8-12 Hz is damped
        only lightly -- lower it to remove tremor).
    filter_order : int
        Butterworth order (the forward-backward pass doubles it). Default 4.
    idle_speed : float
        A demonstration must move faster than this somewhere, m/s; with ``trim="speed"`` the ends
        slower than it are trimmed. Default 0.005.
    trim : {"rest", "speed"}
        Idle-trim rule (step 6): cut the waiting at rest (default), or everything slower than
        ``idle_speed`` at the ends (the rule before; it moves the goal of a slow approach).
    rest_tol : float
        Sensor noise scale, m: at an end of the demonstration, the positions within it of their
        mean are the pen at rest, whose waiting is trimmed (``trim="rest"``, step 6).  Default
        7.5e-5 (0.075 mm = 3 x the 0.02 mm per-axis noise of a sample + one 2^-16 m quantum,
        0.015 mm, of the committed logs).  It must hold a rest's filtered scatter, about one raw
        sample's noise at the LASA logs' 115-230 Hz (a 20 Hz cutoff barely filters there): at
        0.05 mm some committed rests are found only in part and some waiting is kept; at 0.15 mm
        the end of a slow approach is taken for rest and goals move by up to 0.1 mm.  The goal's
        shift is bounded by the rest's own noise, not by ``rest_tol`` (step 6).  0 trims nothing.
        A drift of the waiting pen beyond ``rest_tol`` is kept as motion.
    n_samples : int or "auto"
        Points of the uniform output grid. Default 1000, the paper's experiments' grid.  ``auto``:
        :func:`samples_for` the demonstration's duration, 100 per second and at least 1000 -- a
        20 s demonstration on 1000 points is sampled at 50 Hz, too coarse for the acceleration its
        DMP is fitted to (its fit stalls at 1.4 mm RMS on a real Touch recording; on 100 Hz, 0.4 mm).
    derivative : {"savgol", "spline"}
        How velocity and acceleration are obtained (module docstring). Default "savgol".
    savgol_window : int
        Savitzky-Golay window, points of the output grid (odd). Default 15.
    savgol_order : int
        Savitzky-Golay polynomial order (>= 2 for an acceleration). Default 3.
    """

    drop_nonfinite: bool = False
    drop_backwards: bool = False
    # The range rules (pipeline.runtime.ranges) are checked when the configuration is composed.
    # An interval above max_gap is refused: 0 would refuse every log.
    max_gap: float = ranged(0.05, positive("s"))
    # scipy.signal.butter's; at or above Nyquist the filter is skipped.
    cutoff_hz: float = ranged(20.0, positive("Hz"))
    filter_order: int = ranged(4, integer(1))  # scipy.signal.butter's N
    idle_speed: float = ranged(0.005, at_least(0, "m/s"))
    trim: str = ranged("rest", one_of(TRIMS))
    rest_tol: float = ranged(7.5e-5, at_least(0, "m"))  # 0: no rest is ever recognised, nothing trimmed
    # idmp.validation.check_time needs 3 samples.
    n_samples: int | str = ranged(1000, or_value(AUTO_SAMPLES, integer(3)))
    derivative: str = ranged("savgol", one_of(DERIVATIVES))
    # scipy.signal.savgol_filter's window_length (align rounds an even one up, but the rule asks for odd).
    savgol_window: int = ranged(15, odd(1))
    savgol_order: int = ranged(3, integer(2))  # deriv=2 of a lower order is identically 0


def samples_for(duration: float) -> int:
    """Points of an ``n_samples=auto`` grid over ``duration`` seconds: :data:`SAMPLES_PER_SECOND` per
    second (and one), at least :data:`MIN_SAMPLES`."""
    return max(MIN_SAMPLES, int(np.ceil(round(SAMPLES_PER_SECOND * duration, 9))) + 1)


@dataclass
class AlignedDemo:
    """A clean demonstration on a uniform grid: ``t`` (T,) from 0, ``x, xd, xdd`` (T, 3)."""

    source: str
    index: int
    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray
    report: dict = field(default_factory=dict)


def _clean_samples(
    t: np.ndarray, x: np.ndarray, params: AlignParams, where: str, report: dict
) -> tuple[np.ndarray, np.ndarray]:
    """Steps 1-2: non-finite, backwards and duplicated samples."""
    bad = ~(np.isfinite(t) & np.all(np.isfinite(x), axis=1))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        if not params.drop_nonfinite:
            # The sample and its time on the log's clock, so the fault can be found in the recording.
            raise DataError(
                f"{where}: {int(bad.sum())} non-finite sample(s) (first at t = {t[i]:.6f} s, sample {i}: "
                f"position [{', '.join(f'{v:.6g}' for v in x[i])}]); expected finite times "
                "and positions (align.drop_nonfinite=true drops them)"
            )
        t, x = t[~bad], x[~bad]
    report["n_nonfinite_dropped"] = int(bad.sum())

    latest = np.concatenate([[-np.inf], np.maximum.accumulate(t)[:-1]]) if len(t) else t
    back = t < latest
    if back.any():
        i = int(np.flatnonzero(back)[0])
        if not params.drop_backwards:
            raise DataError(
                f"{where}: time goes backwards at sample {i}: t = {t[i]:.6f} s after {latest[i]:.6f} s "
                f"({int(back.sum())} such sample(s)); expected increasing stamps "
                "(set drop_backwards=True to drop them)"
            )
    dup = t == latest
    report["n_backwards_dropped"] = int(back.sum())
    report["n_duplicates_dropped"] = int(dup.sum())
    keep = ~(back | dup)
    return t[keep], x[keep]


#: Fixed-point iterations of :func:`rest_start` (it settles in 2-4 on every committed log).
REST_ITERATIONS = 20


def rest_start(x: np.ndarray, tol: float, edge: int = 0) -> int:
    """Where the trajectory ``x`` (T, d) is cut before its final rest: the goal's index.

    1. **The rest**: the longest tail of ``x[:T - edge]`` within ``tol`` of its own mean ``p`` -- a
       fixed point of "the contiguous tail within ``tol`` of ``p``" and "``p`` = that tail's mean",
       from ``p = x[T - edge - 1]`` (at most :data:`REST_ITERATIONS` times).  The last ``edge``
       points are left out: there the zero-phase filter converges to the last raw sample, one
       sample's noise off the rest.
    2. **The cut**: the first point of that tail whose distance to ``p`` is at most the median
       distance of the tail's points -- the noise of the rest itself.  So the goal ``x[i]`` is
       within the rest's own noise of ``p``; the approach inside the ``tol`` ball is kept, and of
       the rest only the wait until the noise first brings the position that close.

    Returns ``T - 1`` (nothing cut) when the trajectory ends in motion (the tail is one point).
    Mirrored (``x[::-1]``) it gives the head's cut.
    """
    n = len(x)
    core = x[: max(n - edge, 1)]
    last = len(core) - 1
    start, p = last, core[-1]
    for _ in range(REST_ITERATIONS):
        outside = np.flatnonzero(np.linalg.norm(core - p, axis=1) > tol)
        found = min(int(outside[-1]) + 1, last) if len(outside) else 0
        if found == start:
            break
        start, p = found, core[found:].mean(axis=0)
    if start == last:
        return n - 1
    dist = np.linalg.norm(core[start:] - p, axis=1)
    return start + int(np.flatnonzero(dist <= np.median(dist))[0])


def align(demo: Demonstration, params: AlignParams | None = None) -> AlignedDemo:
    """Clean, filter, trim, resample and differentiate one demonstration (module docstring).

    Raises
    ------
    DataError
        Non-finite or backwards samples (unless dropped), a gap above ``max_gap``, too few
        samples, no motion above ``idle_speed``.
    """
    params = AlignParams() if params is None else params
    where = f"{demo.source}: demonstration {demo.index}"
    t = np.asarray(demo.t, float)
    x = np.asarray(demo.position, float)
    report: dict = {"n_input": int(len(t))}
    t, x = _clean_samples(t, x, params, where, report)
    if len(t) < 4:
        raise DataError(f"{where}: {len(t)} usable samples; expected at least 4")

    dt = np.diff(t)
    nominal = float(np.median(dt))
    big = dt > params.max_gap
    if big.any():
        i = int(np.argmax(dt))
        raise DataError(
            f"{where}: gap of {dt[i]:.4f} s after t = {t[i]:.6f} s ({int(big.sum())} gap(s) above max_gap); "
            f"expected at most max_gap = {params.max_gap} s"
        )
    report["gaps_filled"] = int(np.sum(dt > 1.5 * nominal))
    report["max_interval_s"] = float(dt.max())
    report["dt_nominal"] = nominal

    n_u = int(np.floor((t[-1] - t[0]) / nominal + 1e-9)) + 1
    t_u = t[0] + np.arange(n_u) * nominal
    x_u = CubicSpline(t, x, axis=0)(t_u)

    fs = 1.0 / nominal
    if params.cutoff_hz < 0.5 * fs:
        sos = butter(params.filter_order, params.cutoff_hz, fs=fs, output="sos")
        # pad (odd extension) over ~4 filter time constants, not scipy's 3*(2*len(sos)+1)
        # samples: at 1 kHz those 15 ms leave the start-up transient inside the signal
        padlen = min(max(3 * (2 * len(sos) + 1), int(round(4 * fs / params.cutoff_hz))), n_u - 1)
        x_u = sosfiltfilt(sos, x_u, axis=0, padlen=padlen)
        report["filter"] = (
            f"butterworth order {params.filter_order}, {params.cutoff_hz} Hz, zero-phase (fs {fs:.1f} Hz)"
        )
    else:
        report["filter"] = f"skipped: cutoff {params.cutoff_hz} Hz not below Nyquist {0.5 * fs:.1f} Hz"

    speed = np.linalg.norm(np.gradient(x_u, nominal, axis=0), axis=1)
    moving = np.flatnonzero(speed > params.idle_speed)
    if len(moving) < 2 or moving[-1] - moving[0] < 3:
        raise DataError(
            f"{where}: no motion faster than idle_speed = {params.idle_speed} m/s "
            f"(peak speed {speed.max():.4g} m/s between t = {t[0]:.3f} and {t[-1]:.3f} s)"
        )
    if params.trim == "speed":
        i0, i1 = int(moving[0]), int(moving[-1])
    elif params.trim == "rest":
        edge = int(np.ceil(0.5 * fs / params.cutoff_hz)) if params.cutoff_hz < 0.5 * fs else 0
        i0 = n_u - 1 - rest_start(x_u[::-1], params.rest_tol, edge)
        i1 = rest_start(x_u, params.rest_tol, edge)
    else:
        raise ValueError(f"trim must be one of {', '.join(TRIMS)}, got {params.trim!r}")
    if i1 - i0 < 3:
        raise DataError(
            f"{where}: the demonstration lies within rest_tol = {params.rest_tol} m of its rest "
            f"positions between t = {t[0]:.3f} and {t[-1]:.3f} s; expected a motion beyond it"
        )
    report["trimmed_s"] = (float(t_u[i0] - t_u[0]), float(t_u[-1] - t_u[i1]))

    spline = CubicSpline(t_u, x_u, axis=0)
    n = samples_for(t_u[i1] - t_u[i0]) if params.n_samples == AUTO_SAMPLES else int(params.n_samples)
    t_new = np.linspace(t_u[i0], t_u[i1], n)
    xs = spline(t_new)
    if params.derivative == "spline":
        xd, xdd = spline(t_new, 1), spline(t_new, 2)
    elif params.derivative == "savgol":
        w = min(params.savgol_window | 1, n - (1 - n % 2))
        h = t_new[1] - t_new[0]
        xd = savgol_filter(xs, w, params.savgol_order, deriv=1, delta=h, axis=0, mode="interp")
        xdd = savgol_filter(xs, w, params.savgol_order, deriv=2, delta=h, axis=0, mode="interp")
    else:
        raise ValueError(f"derivative must be one of {', '.join(DERIVATIVES)}, got {params.derivative!r}")
    report.update(
        t_start=float(t_new[0]), duration_s=float(t_new[-1] - t_new[0]), derivative=params.derivative
    )
    return AlignedDemo(demo.source, demo.index, t_new - t_new[0], xs, xd, xdd, report)


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking the direction of ``a`` to the direction of ``b`` (3x3).

    Rodrigues' formula about ``a x b``; for opposite vectors, a half turn about an axis
    perpendicular to ``a``.
    """
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if c < -1 + 1e-12:
        axis = np.cross(a, np.eye(3)[np.argmin(np.abs(a))])
        axis /= np.linalg.norm(axis)
        return 2 * np.outer(axis, axis) - np.eye(3)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1 + c)


def align_styles(
    demos: list[AlignedDemo], *, start: np.ndarray | None = None, goal: np.ndarray | None = None
) -> list[AlignedDemo]:
    """Map every demonstration onto a common start and goal.

    Transform (per demonstration, with its own start ``x0 = x[0]`` and goal ``g = x[-1]``)::

        x' = S + s R (x - x0),   xd' = s R xd,   xdd' = s R xdd,
        s = |G - S| / |g - x0|,  R = rotation_between(g - x0, G - S)

    a similarity (uniform scale, the smallest rotation, translation) -- the shape of each style is
    kept and ``x'[0] = S``, ``x'[-1] = G`` exactly.  ``S`` and ``G`` default to the mean start and
    mean goal.  A demonstration whose own start and goal coincide (``|g - x0|`` below 1 um) is only
    translated (a closed shape has no direction to align).  Time is not changed.  The transform is
    recorded in ``report["style_transform"]``.
    """
    if not demos:
        return []
    S = np.mean([d.x[0] for d in demos], axis=0) if start is None else np.asarray(start, float)
    G = np.mean([d.x[-1] for d in demos], axis=0) if goal is None else np.asarray(goal, float)
    out = []
    for d in demos:
        x0, g = d.x[0], d.x[-1]
        span, target = g - x0, G - S
        if np.linalg.norm(span) < 1e-6 or np.linalg.norm(target) < 1e-6:
            s, R = 1.0, np.eye(3)
        else:
            s, R = float(np.linalg.norm(target) / np.linalg.norm(span)), rotation_between(span, target)
        A = s * R
        x = S + (d.x - x0) @ A.T
        if s != 1.0 or not np.array_equal(R, np.eye(3)):
            x[-1] = G  # exact, not up to rounding
        rep = dict(
            d.report,
            style_transform={"scale": s, "rotation": R.tolist(), "x0": x0.tolist(), "start": S.tolist()},
        )
        out.append(dataclasses.replace(d, x=x, xd=d.xd @ A.T, xdd=d.xdd @ A.T, report=rep))
    return out
