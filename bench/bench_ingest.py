"""Ingest benchmark: the whole LASA set through read -> segment -> align, and reader throughput.

Run ``python bench/bench_ingest.py [--data data/] [--repeat 3]``.  Prints

* the wall time of ingest + align of all 30 LASA shapes x 7 demonstrations (target < 10 s);
* messages per second of ``pipeline.logs.reader.read_log`` (fast PoseStamped path, and with
  ``pose_decoder="generic"``) beside mcap-ros2-support's generic decoder
  (``make_reader(..., decoder_factories=[DecoderFactory()])``, CRC validation on, as ours) and
  ``mcap_ros2.reader.read_ros2_messages``, over the same files in the same run, and the ratios.

Best of ``--repeat`` runs for each figure (the machine is shared).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.reader import read_ros2_messages
from tqdm import tqdm

from pipeline.logs.reader import read_log
from pipeline.logs.sources import expand
from pipeline.processing.preprocess import AlignParams, align
from pipeline.processing.segment import segment


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def ingest_and_align(files: list[Path]) -> int:
    n = 0
    params = AlignParams()
    for f in files:
        for d in segment(read_log(f), min_samples=500):
            align(d, params)
            n += 1
    return n


def count_ours(files: list[Path], pose_decoder: str) -> int:
    n = 0
    for f in files:
        log = read_log(f, pose_decoder=pose_decoder)
        n += len(log.t) + len(log.button_t)
    return n


def count_mcap_ros2_reader(files: list[Path]) -> int:
    n = 0
    for f in files:
        with open(f, "rb") as fh:
            reader = make_reader(fh, validate_crcs=True, decoder_factories=[DecoderFactory()])
            for _ in reader.iter_decoded_messages():
                n += 1
    return n


def count_read_ros2_messages(files: list[Path]) -> int:
    return sum(sum(1 for _ in read_ros2_messages(str(f))) for f in files)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--data", default="data", help="directory holding lasa/*.mcap (python -m pipeline.datagen.make_data)"
    )
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    files = [r.path for r in expand(str(Path(args.data) / "lasa" / "*.mcap"))]

    t, n_demos = _best(lambda: ingest_and_align(files), args.repeat)
    print(f"ingest + align, {len(files)} LASA shapes, {n_demos} demonstrations: {t:.2f} s (target < 10 s)")

    rows = []
    for name, fn in tqdm(
        [
            ("read_log (fast PoseStamped path)", lambda: count_ours(files, "fast")),
            ("read_log (pose_decoder='generic')", lambda: count_ours(files, "generic")),
            ("mcap make_reader + mcap_ros2 DecoderFactory", lambda: count_mcap_ros2_reader(files)),
            ("mcap_ros2.reader.read_ros2_messages", lambda: count_read_ros2_messages(files)),
        ],
        desc="throughput",
        leave=False,
    ):
        secs, n = _best(fn, args.repeat)
        rows.append((name, n, secs, n / secs))
    ref = rows[2][3]
    print(f"{'reader':46s} {'messages':>9s} {'seconds':>8s} {'msg/s':>10s} {'vs mcap_ros2':>12s}")
    for name, n, secs, rate in rows:
        print(f"{name:46s} {n:9d} {secs:8.3f} {rate:10.0f} {rate / ref:11.1f}x")


if __name__ == "__main__":
    main()
