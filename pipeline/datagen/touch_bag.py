"""A stand-in for one's own bag: a demonstration session as a Geomagic Touch driver records it.

``python -m pipeline.datagen.touch_bag OUT`` writes a rosbag2 directory (MCAP storage, rosbags' own writer)
the
way the Touch ROS 2 drivers (omni_common's ``omni_state`` and its ports) and ``ros2 bag record`` leave
it -- not the way this project writes its logs:

* ``/phantom/pose`` -- ``geometry_msgs/msg/PoseStamped`` in metres, stamped with the *device's* clock
  (seconds since it was switched on), received ~1 ms later on the host's clock (the log time);
* ``/phantom/button`` -- ``omni_msgs/msg/OmniButtonEvent`` (``grey_button`` held while recording), a
  driver type the bag's Humble-era readers do not know without its definition;
* ``/phantom/joint_states`` -- ``sensor_msgs/msg/JointState`` (waist, shoulder, elbow, yaw, pitch,
  roll), the inverse kinematics of the pose for :mod:`pipeline.robots.haptic_devices`'s ``geomagic_touch``.

The motion is LASA's recorded ``Angle`` shape (:func:`pipeline.datagen.make_data.lasa_log`), moved into the
Touch's workspace.  Deterministic: the same call writes the same messages.

``python -m pipeline.datagen.touch_bag OUT --seconds 30 [--seed 0]`` writes a long session instead
(:func:`long_session`, :func:`write_long_touch_bag`), same topics and types: ONE demonstration, the grey
button held for ``--seconds``, of several strokes drawn on the table one after another (a 20 s session has
about a dozen, 2 m of path):

* each stroke a LASA demonstration of a shape drawn at random (:func:`pipeline.datagen.make_data.lasa_demos`),
  20-80 mm across, tilted by up to 20 degrees, placed anywhere in a 200 x 100 mm patch of the table about
  mid-workspace; between strokes the pen lifts 3-8 mm and moves in a minimum-jerk line to the next;
* rests of 0.5 s, the pen still, after the press and before the release (the pipeline's align trims them);
* a speed a hand reaches with a Touch: at most :data:`PEAK_SPEED` = 0.3 m/s, and 4 m/s^2.  Each stroke
  keeps its recording's speed profile (slower in the turns), scaled to a peak drawn from 0.12-0.3 m/s;
  moves in the air peak at 0.25 m/s; a session averages ~0.12 m/s while the pen moves.  0.3 m/s is the
  top of a hand's range on a Touch: its stylus carries the device's arm and gimbal along, and a user drawing
  with it moves at 0.05-0.2 m/s, faster only in a dash; the recording's own timing (LASA, on a tablet)
  is 5-10 times slower, which would not test the pipeline at a hand's speed;
* sampled at :data:`LONG_RATE_HZ` = 1 kHz, the rate of the ROS 2 ``omni_state`` driver (its launch file's
  ``publish_rate``), with the sensor noise and position grid of :mod:`pipeline.datagen.make_data`.

Deterministic for a given ``--seed``.
"""

from __future__ import annotations

import shutil
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from scipy.interpolate import CubicSpline
from scipy.ndimage import gaussian_filter1d

from pipeline.datagen.make_data import NOISE_M, QUANTUM_M, T0_NS, lasa_demos, lasa_log, lasa_shapes
from pipeline.geometry.paths import minimum_jerk
from pipeline.logs.typestore import shipped_msg_files
from pipeline.robots.haptic_devices import DeviceModel, device
from pipeline.runtime.cli import argument_parser

__all__ = [
    "DEVICE_CLOCK_NS",
    "LONG_RATE_HZ",
    "PEAK_ACCELERATION",
    "PEAK_SPEED",
    "LongSession",
    "long_session",
    "pen_speed",
    "write_driver_bag",
    "write_long_touch_bag",
    "write_touch_bag",
]

#: The device's clock at the first sample: 812.5 s since it was switched on.
DEVICE_CLOCK_NS = 812_500_000_000
#: Receive latency of the driver's messages on the host (log time - header stamp).
LATENCY_NS = 1_000_000
BUTTON = "omni_msgs/msg/OmniButtonEvent"
#: A resting wrist: the gimbal's joints (yaw, pitch, roll) held where the stylus points along the arm.
GIMBAL = (np.pi, -0.7, 0.0)

# --- The long session (long_session) -------------------------------------------------------------------
#: Sample rate of a long session: omni_common's ``omni_state`` publishes at its ``publish_rate``, 1000 Hz
#: in the ROS 2 port's launch file (MarylandRoboticsCenter/Geomagic_Touch_ROS2,
#: ``omni_common/launch/omni_state.launch.py``), the device's own servo rate.
LONG_RATE_HZ = 1000.0
#: The pen's peak speed in a long session, m/s: nothing in it moves faster (:func:`pen_speed`); why 0.3:
#: the module docstring.
PEAK_SPEED = 0.3
#: The pen's peak acceleration in a long session, m/s^2.  Without it a small stroke with corners, played at
#: a dash's speed, would turn them at 20 m/s^2 and more: a hand turns a corner more slowly than it runs.
PEAK_ACCELERATION = 4.0
#: Each stroke's own peak speed is drawn from this range (m/s): slow careful strokes to dashes.
STROKE_PEAK = (0.12, PEAK_SPEED)
#: Peak speed of the moves in the air between strokes (m/s): a hand moving the pen to the next stroke
#: is quick but aims, a little under its fastest strokes.
TRANSFER_PEAK = 0.25
#: The shortest move in the air (s): even a hop to a stroke next door takes the hand that long.
TRANSFER_MIN_S = 0.4
#: Size of a stroke (m): the larger side of its bounding box, hand-sized.
STROKE_SIZE = (0.020, 0.080)
#: Strokes are placed inside this rectangle (x, y; m) about mid-workspace, the span of a real recording
#: on the table (the Touch's x to the user's right, y away from the user, z up; haptic_devices).
WORKSPACE = (0.200, 0.100)
#: Lift of the pen between strokes (m).
LIFT = (0.003, 0.008)
#: A stroke's in-plane rotation from the LASA shape's own (rad): one draws at a slant.
TILT = np.deg2rad(20.0)
#: Rest, pen still on the table, right after the press and before the release (s).
REST_S = 0.5
#: Samples before the press and after the release (s), as a recording started before the demonstration.
IDLE_S, AFTER_S = 0.3, 0.2
#: Share of a stroke's duration over which it starts (and ends) from rest: LASA's recordings start and
#: stop with some speed, a pen on paper does not.
RAMP = 0.15
#: Smoothing of a LASA recording (Gaussian, standard deviation in its samples, of 1000).  Its speed wiggles
#: with a period of ~30 samples (the tablet's own sampling, resampled): played in the ~1 s a stroke takes
#: here, a 30 Hz shake no hand makes.  20 samples (~20 ms) leave a hand's band, a few Hz; corners round
#: by ~2 mm.
SMOOTH = 20.0


def _store():
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(shipped_msg_files()[BUTTON].read_text(), BUTTON))
    return store


def _centre(model: DeviceModel) -> np.ndarray:
    """Mid-workspace: the pen position of the published joints (0, 0.6, -0.3)."""
    return model.forward([[0.0, 0.6, -0.3]])[0][0]


def write_driver_bag(
    out: str | Path,
    t: np.ndarray,
    position: np.ndarray,
    button_t: np.ndarray,
    button_pressed: np.ndarray,
    *,
    time_origin_ns: int = T0_NS,
) -> Path:
    """Write pen positions and button events as the Touch driver's rosbag2 directory at ``out``.

    Parameters
    ----------
    out
        The directory to write (replaced if it exists).
    t
        Sample times, s, from the first sample (0): the device's clock from :data:`DEVICE_CLOCK_NS` in
        the header stamps, the host's from ``time_origin_ns`` (+ :data:`LATENCY_NS`) in the log times.
    position
        ``(len(t), 3)`` pen positions in the driver's pose frame, m; the joint states are their inverse
        kinematics (``geomagic_touch``) with the wrist at :data:`GIMBAL`.
    button_t, button_pressed
        Grey-button events: times on ``t``'s clock and the new state.
    time_origin_ns
        The host's clock at ``t = 0``.

    Returns
    -------
    Path
        ``out``.
    """
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    model = device("geomagic_touch")
    q = np.column_stack([model.inverse(position), np.tile(GIMBAL, (len(position), 1))])
    log_ns = time_origin_ns + np.round(t * 1e9).astype(np.int64) + LATENCY_NS
    stamp_ns = DEVICE_CLOCK_NS + np.round(t * 1e9).astype(np.int64)
    store = _store()
    T, H, PS = (
        store.types[n]
        for n in ("builtin_interfaces/msg/Time", "std_msgs/msg/Header", "geometry_msgs/msg/PoseStamped")
    )
    P, Pt, Q = (
        store.types[n]
        for n in ("geometry_msgs/msg/Pose", "geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion")
    )
    JS, B = store.types["sensor_msgs/msg/JointState"], store.types[BUTTON]

    def header(ns: int, frame: str) -> object:
        return H(stamp=T(sec=int(ns // 10**9), nanosec=int(ns % 10**9)), frame_id=frame)

    rows: list[tuple[int, int, bytes]] = []  # (log time, topic order, message)
    for lt, st, p, qq in zip(log_ns, stamp_ns, position, q):
        pose = PS(
            header=header(st, "base"), pose=P(position=Pt(*map(float, p)), orientation=Q(0.0, 0.0, 0.0, 1.0))
        )
        rows.append((int(lt), 0, store.serialize_cdr(pose, PS.__msgtype__)))
        js = JS(
            header=header(st, ""),
            name=list(model.joint_names),
            position=np.asarray(qq, float),
            velocity=np.zeros(0),
            effort=np.zeros(0),
        )
        rows.append((int(lt), 2, store.serialize_cdr(js, JS.__msgtype__)))
    for bt, pressed in zip(button_t, button_pressed):
        lt = time_origin_ns + int(round(bt * 1e9)) + LATENCY_NS
        rows.append((lt, 1, store.serialize_cdr(B(grey_button=int(pressed), white_button=0), BUTTON)))
    rows.sort(key=lambda r: (r[0], r[1]))
    topics = (
        ("/phantom/pose", PS.__msgtype__),
        ("/phantom/button", BUTTON),
        ("/phantom/joint_states", JS.__msgtype__),
    )
    with Rosbag2Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = [w.add_connection(topic, msgtype, typestore=store) for topic, msgtype in topics]
        for lt, k, data in rows:
            w.write(conns[k], lt, data)
    return out


def write_touch_bag(out: str | Path, shape: str = "Angle", n_demos: int = 3) -> Path:
    """Write the session (its first ``n_demos`` demonstrations) as a rosbag2 directory at ``out``."""
    log, _ = lasa_log(shape)
    releases = np.flatnonzero(~log.button_pressed)
    end = float(log.button_t[releases[n_demos - 1]]) + 0.2  # the session stops after the last release
    keep = log.t <= end
    position = _centre(device("geomagic_touch")) + log.position[keep]  # the planar shape, on the table
    events = log.button_t <= end
    return write_driver_bag(
        out,
        log.t[keep],
        position,
        log.button_t[events],
        log.button_pressed[events],
        time_origin_ns=log.time_origin_ns,
    )


# --------------------------------------------------------------------------------------------------------
# The long session
# --------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LongSession:
    """A long session as :func:`long_session` makes it (times from the first sample, s; metres).

    ``position`` is what the driver publishes (sensor noise, the encoders' grid), ``truth`` the pen's
    motion without them; ``shapes`` names the LASA shape (and demonstration) of each stroke, in order.
    """

    t: np.ndarray
    position: np.ndarray
    truth: np.ndarray
    button_t: np.ndarray
    button_pressed: np.ndarray
    shapes: tuple[str, ...]

    @property
    def held(self) -> np.ndarray:
        """The samples of the demonstration: button pressed."""
        return (self.t >= self.button_t[0]) & (self.t <= self.button_t[-1])


@dataclass(frozen=True)
class _Piece:
    """A stretch of motion: ``at(u)`` for ``u`` in [0, 1] over ``duration`` s."""

    duration: float
    at: Callable[[np.ndarray], np.ndarray]  # (n,) -> (n, 3)


def _ramp_warp(u: np.ndarray, a: float = RAMP) -> np.ndarray:
    """A time warp of [0, 1] onto itself whose rate rises from 0 over the first ``a`` (minimum-jerk) and
    falls back to 0 over the last ``a``, constant between: the integral of that rate, normalised.

    The minimum-jerk ramp :math:`s(v) = 10v^3 - 15v^4 + 6v^5` integrates to
    :math:`a (2.5v^4 - 3v^5 + v^6)`, :math:`a/2` over a whole ramp; the warp is C3, so a stroke played
    through it starts and stops with zero velocity and acceleration.
    """
    u = np.clip(u, 0.0, 1.0)

    def ramp(v: np.ndarray) -> np.ndarray:
        v = np.clip(v, 0.0, 1.0)
        return a * v**4 * (2.5 - 3 * v + v**2)

    # start ramp, the flat middle, and the end ramp (mirrored)
    w = ramp(u / a) + np.clip(u - a, 0.0, 1.0 - 2 * a) + (a / 2 - ramp((1.0 - u) / a)) * (u > 1.0 - a)
    return w / (1.0 - a)


def _duration(at: Callable[[np.ndarray], np.ndarray], speed: float, n: int = 20001) -> float:
    """The shortest duration (s) of the piece ``at`` (on [0, 1]) that keeps it within ``speed`` and
    :data:`PEAK_ACCELERATION`: its peak speed scales as 1/duration, its peak acceleration as 1/duration^2.
    """
    u = np.linspace(0.0, 1.0, n)
    x = at(u)
    rate = np.linalg.norm(np.diff(x, axis=0), axis=1).max() * (n - 1)
    curve = np.linalg.norm(np.diff(x, 2, axis=0), axis=1).max() * (n - 1) ** 2
    return float(max(rate / speed, np.sqrt(curve / PEAK_ACCELERATION)))


def _stroke(rng: np.random.Generator, shapes: list[str]) -> tuple[str, _Piece]:
    """One LASA demonstration, re-sized, tilted, placed in the workspace and re-timed (module docs)."""
    shape = shapes[int(rng.integers(len(shapes)))]
    _, demos = lasa_demos(shape)
    k = int(rng.integers(len(demos)))
    demo = demos[k]
    tilt = rng.uniform(-TILT, TILT)
    c, s = np.cos(tilt), np.sin(tilt)
    xy = gaussian_filter1d(demo.x[:, :2], SMOOTH, axis=0, mode="nearest") @ np.array([[c, s], [-s, c]])
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    size = rng.uniform(*STROKE_SIZE)
    xy = (xy - (lo + hi) / 2) * (size / np.max(hi - lo))
    half = (hi - lo) * (size / np.max(hi - lo)) / 2
    room = np.array(WORKSPACE) / 2 - half  # where its centre can go with the whole stroke inside
    xy = xy + rng.uniform(-room, room)
    # LASA's own timing (a human's: slower in the turns) on normalised time, started and stopped from rest
    path = CubicSpline(demo.t / demo.t[-1], np.column_stack([xy, np.zeros(len(xy))]), axis=0)

    def at(u: np.ndarray) -> np.ndarray:
        return path(_ramp_warp(u))

    peak = rng.uniform(*STROKE_PEAK)
    return f"{shape}[{k}]", _Piece(_duration(at, peak), at)


def _transfer(a: np.ndarray, b: np.ndarray, lift: float) -> _Piece:
    """The pen in the air from ``a`` to ``b``: a minimum-jerk line, lifted by ``lift`` on the way."""

    def at(u: np.ndarray) -> np.ndarray:
        s = minimum_jerk(u)[:, None]
        x = a + (b - a) * s
        x[:, 2] += lift * np.sin(np.pi * s[:, 0])
        return x

    return _Piece(max(TRANSFER_MIN_S, _duration(at, TRANSFER_PEAK)), at)


def long_session(seconds: float, seed: int = 0, rate_hz: float = LONG_RATE_HZ) -> LongSession:
    """One long demonstration of several strokes, as a Touch records it (the module's long mode).

    The button is pressed after :data:`IDLE_S` and held for ``seconds``: a rest of :data:`REST_S`, then
    strokes one after another, then a rest, then the release (and :data:`AFTER_S` more samples).  Each
    stroke is a demonstration of a LASA shape drawn at random (:func:`lasa_demos`, recorded human
    handwriting), tilted by up to :data:`TILT`, scaled to :data:`STROKE_SIZE` and placed at random in
    :data:`WORKSPACE` on the table (z = 0 about mid-workspace); it keeps the recording's own speed
    profile, started and ended from rest (:func:`_ramp_warp`), played so fast that its peak speed is
    drawn from :data:`STROKE_PEAK` (slower where its turns would exceed :data:`PEAK_ACCELERATION`).
    Between strokes the pen is lifted by :data:`LIFT` and moved along a minimum-jerk line (peak
    :data:`TRANSFER_PEAK`, at least :data:`TRANSFER_MIN_S`).  Strokes are added while they fit; the motion
    is then slowed uniformly to fill the time exactly, so no speed exceeds :data:`PEAK_SPEED`.  Positions
    get the driver's sensor noise and grid (``NOISE_M``, ``QUANTUM_M`` of :mod:`pipeline.datagen.make_data`).
    Deterministic for a given ``seed``.

    Parameters
    ----------
    seconds
        How long the button is held, s (at least 4: two rests and 3 s of strokes).
    seed
        Chooses the strokes, their sizes, places and speeds, and the noise.
    rate_hz
        Sample rate (default :data:`LONG_RATE_HZ`).
    """
    motion_s = seconds - 2 * REST_S
    if motion_s < 3.0:
        raise ValueError(f"a long session lasts at least {2 * REST_S + 3.0:g} s, not {seconds:g}")
    rng = np.random.default_rng(seed)
    shapes = lasa_shapes()
    names, pieces = [], []
    used = 0.0
    while True:
        name, stroke = _stroke(rng, shapes)
        lift = rng.uniform(*LIFT)
        hop = [_transfer(pieces[-1].at(np.ones(1))[0], stroke.at(np.zeros(1))[0], lift)] if pieces else []
        more = sum(p.duration for p in hop) + stroke.duration
        if used + more > motion_s:
            if pieces:
                break
            continue  # a first stroke longer than the whole session: draw another
        pieces += [*hop, stroke]
        names.append(name)
        used += more
    stretch = motion_s / used  # >= 1: slower, never faster than drawn

    n = int(round((IDLE_S + seconds + AFTER_S) * rate_hz)) + 1
    t = np.arange(n) / rate_hz
    press = IDLE_S
    start = np.concatenate([[0.0], np.cumsum([p.duration * stretch for p in pieces])]) + press + REST_S
    truth = np.empty((n, 3))
    truth[t < start[0]] = pieces[0].at(np.zeros(1))[0]
    for p, a, b in zip(pieces, start[:-1], start[1:]):
        inside = (t >= a) & (t < b)
        truth[inside] = p.at((t[inside] - a) / (b - a))
    truth[t >= start[-1]] = pieces[-1].at(np.ones(1))[0]
    truth = _centre(device("geomagic_touch")) + truth
    position = truth + rng.normal(0.0, NOISE_M, truth.shape)
    position = np.round(position / QUANTUM_M) * QUANTUM_M
    return LongSession(
        t=t,
        position=position,
        truth=truth,
        button_t=np.array([press, press + seconds]),
        button_pressed=np.array([True, False]),
        shapes=tuple(names),
    )


def write_long_touch_bag(
    out: str | Path, seconds: float, seed: int = 0, rate_hz: float = LONG_RATE_HZ
) -> Path:
    """Write :func:`long_session` ``(seconds, seed, rate_hz)`` as the Touch driver's rosbag2 directory."""
    s = long_session(seconds, seed, rate_hz)
    return write_driver_bag(out, s.t, s.position, s.button_t, s.button_pressed)


def pen_speed(t: np.ndarray, x: np.ndarray, window_s: float = 0.02) -> np.ndarray:
    """The pen's speed (m/s) at each sample, as a central difference over ``window_s``.

    A difference over one 1 ms sample would measure the sensor noise (0.02 mm per ms is 20 mm/s); over
    20 ms it is down to ~1.5 mm/s while a hand's motion (a few Hz) is unchanged.  Samples closer than
    ``window_s / 2`` to either end get the nearest full window's.
    """
    t, x = np.asarray(t, float), np.asarray(x, float)
    k = max(1, int(round(window_s / 2 / np.median(np.diff(t)))))
    if len(t) <= 2 * k:
        return np.zeros(len(t))
    v = np.linalg.norm(x[2 * k :] - x[: -2 * k], axis=1) / (t[2 * k :] - t[: -2 * k])
    return np.concatenate([np.full(k, v[0]), v, np.full(k, v[-1])])


def main(argv: list[str] | None = None) -> int:
    ap = argument_parser("pipeline.datagen.touch_bag", __doc__)
    ap.add_argument("out", help="the rosbag2 directory to write (replaced if it exists)")
    ap.add_argument(
        "--shape",
        default=None,
        choices=lasa_shapes(),
        metavar="SHAPE",
        help="a LASA shape (default: Angle)",
    )
    ap.add_argument("--demos", type=int, default=None, help="demonstrations in the session (default: 3)")
    ap.add_argument(
        "--seconds",
        type=float,
        default=None,
        help="write a long session instead: ONE demonstration of several strokes, the button held this "
        f"long (s, at least {2 * REST_S + 3.0:g}; strokes of LASA shapes, at most {PEAK_SPEED} m/s, "
        f"{LONG_RATE_HZ:g} Hz)",
    )
    ap.add_argument("--seed", type=int, default=None, help="the long session's strokes (default: 0)")
    args = ap.parse_args(argv)
    if args.seconds is not None:
        if args.shape is not None or args.demos is not None:
            ap.error("--seconds writes a session of its own strokes: without --shape and --demos")
        if args.seconds < 2 * REST_S + 3.0:
            ap.error(f"--seconds: at least {2 * REST_S + 3.0:g}, not {args.seconds:g}")
    elif args.seed is not None:
        ap.error("--seed chooses a long session's strokes: with --seconds")
    shape = args.shape or "Angle"
    demos = 3 if args.demos is None else args.demos
    if args.seconds is None:
        available = len(lasa_demos(shape)[1])
        if not 1 <= demos <= available:
            ap.error(f"--demos: {shape} has {available} demonstrations, not {demos}")
    session = None if args.seconds is None else long_session(args.seconds, args.seed or 0)
    try:
        if session is None:
            path = write_touch_bag(args.out, shape, demos)
        else:
            path = write_driver_bag(
                args.out, session.t, session.position, session.button_t, session.button_pressed
            )
    except OSError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    size = sum(f.stat().st_size for f in path.iterdir())
    print(f"{path}: a Touch driver's rosbag2 directory, {size / 1024:.0f} KiB")
    if session is not None:
        held = session.held
        v = pen_speed(session.t[held], session.truth[held])
        length = np.linalg.norm(np.diff(session.truth[held], axis=0), axis=1).sum()
        print(
            f"one demonstration of {args.seconds:g} s at {LONG_RATE_HZ:g} Hz: {len(session.shapes)} strokes"
            f" ({', '.join(session.shapes)}), {length * 1e3:.0f} mm, peak {v.max():.3f} m/s,"
            f" mean {np.mean(v[v > 0.005]):.3f} m/s while moving"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
