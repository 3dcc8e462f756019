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
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from pipeline.datagen.make_data import lasa_demos, lasa_log, lasa_shapes
from pipeline.logs.typestore import shipped_msg_files
from pipeline.robots.haptic_devices import device
from pipeline.runtime.cli import argument_parser

__all__ = ["DEVICE_CLOCK_NS", "write_touch_bag"]

#: The device's clock at the first sample: 812.5 s since it was switched on.
DEVICE_CLOCK_NS = 812_500_000_000
#: Receive latency of the driver's messages on the host (log time - header stamp).
LATENCY_NS = 1_000_000
BUTTON = "omni_msgs/msg/OmniButtonEvent"
#: A resting wrist: the gimbal's joints (yaw, pitch, roll) held where the stylus points along the arm.
GIMBAL = (np.pi, -0.7, 0.0)


def _store():
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(shipped_msg_files()[BUTTON].read_text(), BUTTON))
    return store


def write_touch_bag(out: str | Path, shape: str = "Angle", n_demos: int = 3) -> Path:
    """Write the session (its first ``n_demos`` demonstrations) as a rosbag2 directory at ``out``."""
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    log, _ = lasa_log(shape)
    releases = np.flatnonzero(~log.button_pressed)
    end = float(log.button_t[releases[n_demos - 1]]) + 0.2  # the session stops after the last release
    keep = log.t <= end
    model = device("geomagic_touch")
    centre = model.forward([[0.0, 0.6, -0.3]])[0][0]  # mid-workspace
    position = centre + log.position[keep]  # the planar shape, held in front of the user
    q = np.column_stack([model.inverse(position), np.tile(GIMBAL, (int(keep.sum()), 1))])
    log_ns = log.time_origin_ns + np.round(log.t[keep] * 1e9).astype(np.int64) + LATENCY_NS
    stamp_ns = DEVICE_CLOCK_NS + np.round(log.t[keep] * 1e9).astype(np.int64)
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
    for bt, pressed in zip(log.button_t, log.button_pressed):
        if bt <= end:
            lt = log.time_origin_ns + int(round(bt * 1e9)) + LATENCY_NS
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


def main(argv: list[str] | None = None) -> int:
    ap = argument_parser("pipeline.datagen.touch_bag", __doc__)
    ap.add_argument("out", help="the rosbag2 directory to write (replaced if it exists)")
    ap.add_argument(
        "--shape",
        default="Angle",
        choices=lasa_shapes(),
        metavar="SHAPE",
        help="a LASA shape (default: Angle)",
    )
    ap.add_argument("--demos", type=int, default=3, help="demonstrations in the session (default: 3)")
    args = ap.parse_args(argv)
    available = len(lasa_demos(args.shape)[1])
    if not 1 <= args.demos <= available:
        ap.error(f"--demos: {args.shape} has {available} demonstrations, not {args.demos}")
    try:
        path = write_touch_bag(args.out, args.shape, args.demos)
    except OSError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    size = sum(f.stat().st_size for f in path.iterdir())
    print(f"{path}: a Touch driver's rosbag2 directory, {size / 1024:.0f} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
