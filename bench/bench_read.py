"""Read benchmark: PoseStamped messages per second through our bag reader and its two peers.

Run ``python bench/bench_read.py [--seconds 60] [--rate 1000] [--repeat 3]``.  Writes one rosbag2
directory (MCAP storage, rosbags' own writer) holding ``seconds x rate`` PoseStamped messages, then
reads all of them, in the same run and from the same file, by

* ``open_bag + decode_pose_cdr`` -- :func:`pipeline.logs.bags.open_bag` (CRC-validated scan) and the
  vectorised fixed-layout decoder over ``stream.raw`` (what the pose topic takes);
* ``open_bag + per message`` -- the same, decoding every message with ``stream.decode``
  (mcap-ros2-support's decoder behind our error wrapping);
* ``mcap_ros2.read_ros2_messages`` -- mcap-ros2-support's reader and decoder over the split file;
* ``rosbags AnyReader + deserialize_cdr`` -- rosbags' reader and generated deserialiser.

Each figure is the best of ``--repeat`` runs (the machine is shared); every method must return the
same positions (checked), so no method wins by skipping work.  Prints msg/s and the ratio of each
method to each other.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_typestore

from pipeline.logs.bags import open_bag
from pipeline.logs.cdr import decode_pose_cdr, encode_pose_cdr
from pipeline.logs.haptic_log import POSE_STAMPED

TOPIC = "/phantom/pose"
T0 = 1_700_000_000_000_000_000


def write_bag(root: Path, seconds: float, rate: float) -> tuple[Path, np.ndarray]:
    """A rosbag2 (MCAP) directory of PoseStamped samples; returns it and the positions written."""
    n = int(seconds * rate)
    stamps = T0 + np.round(np.arange(n) * 1e9 / rate).astype(np.int64)
    t = (stamps - T0) * 1e-9
    pos = np.column_stack([0.05 * np.sin(t), 0.03 * np.cos(2 * t), 0.01 * t])
    store = get_typestore(Stores.ROS2_HUMBLE)
    path = root / "bench_bag"
    with Rosbag2Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection(TOPIC, POSE_STAMPED, typestore=store)
        # The fast encoder's bytes are rosbags' and mcap-ros2-support's own
        # (tests/pipeline/logs/test_bags.py).
        for s, data in zip(stamps, encode_pose_cdr(stamps, pos, "phantom_base")):
            w.write(conn, int(s), data)
    return path, pos


def ours_fast(bag: Path) -> np.ndarray:
    stream = open_bag(bag, topics=[TOPIC]).topics[TOPIC]
    out = decode_pose_cdr(stream.raw)
    assert out is not None
    return out[1]


def ours_per_message(bag: Path) -> np.ndarray:
    stream = open_bag(bag, topics=[TOPIC]).topics[TOPIC]
    return np.array([(p.x, p.y, p.z) for p in (m.pose.position for m in stream.messages())])


def mcap_ros2(bag: Path) -> np.ndarray:
    (f,) = bag.glob("*.mcap")
    msgs = read_ros2_messages(str(f), topics=[TOPIC])
    return np.array([(p.x, p.y, p.z) for p in (m.ros_msg.pose.position for m in msgs)])


def rosbags(bag: Path) -> np.ndarray:
    store = get_typestore(Stores.ROS2_HUMBLE)
    out = []
    with AnyReader([bag], default_typestore=store) as reader:
        conns = [c for c in reader.connections if c.topic == TOPIC]
        for conn, _, raw in reader.messages(connections=conns):
            p = store.deserialize_cdr(raw, conn.msgtype).pose.position
            out.append((p.x, p.y, p.z))
    return np.array(out)


METHODS: dict[str, Callable[[Path], np.ndarray]] = {
    "open_bag + decode_pose_cdr": ours_fast,
    "open_bag + per message": ours_per_message,
    "mcap_ros2.read_ros2_messages": mcap_ros2,
    "rosbags AnyReader + deserialize_cdr": rosbags,
}


def best_of(fn: Callable[[Path], np.ndarray], bag: Path, repeat: int) -> tuple[float, np.ndarray]:
    best, out = float("inf"), np.zeros(0)
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(bag)
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag, pos = write_bag(Path(tmp), args.seconds, args.rate)
        n = len(pos)
        rates = {}
        for name, fn in METHODS.items():
            seconds, got = best_of(fn, bag, args.repeat)
            np.testing.assert_array_equal(got, pos, err_msg=name)
            rates[name] = n / seconds
    width = max(map(len, rates))
    short = [f"x {k + 1}" for k in range(len(rates))]
    print(f"PoseStamped read, {n} messages ({args.seconds:g} s at {args.rate:g} Hz), best of {args.repeat}")
    print(f"{'':4}{'method':<{width}}  {'msg/s':>12}  " + "  ".join(f"{s:>7}" for s in short))
    for k, (name, r) in enumerate(rates.items()):
        ratios = "  ".join(f"{r / other:7.2f}" for other in rates.values())
        print(f"{k + 1:>2}. {name:<{width}}  {r:12,.0f}  {ratios}")
    print("(x k: the method's msg/s divided by method k's)")


if __name__ == "__main__":
    main()
