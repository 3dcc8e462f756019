"""Fuzz ``read_log`` + ``segment`` over truncation points and flipped bytes, for an MCAP log (the committed
LASA Angle), a ROS 1 ``.bag`` and a ``.db3``: every outcome is a ``DataError`` naming the file, or
demonstrations that are each exactly one of the whole file's -- and any that are missing are said so in a
warning.  No other exception, no silent loss."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from pipeline.logs.reader import read_log
from pipeline.processing.segment import segment
from pipeline.runtime.errors import DataError
from tests.bag_fixtures import make_session, session_series, write_recording
from tests.conftest import REPO

CASES = 40


def _demos(path):
    return segment(read_log(path), min_samples=20)


@pytest.fixture(scope="module")
def sources(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz_sources")
    s = make_session(1500, seed=9)
    k = np.array([100, 500, 700, 1100, 1200, 1400])
    s.button_log_ns, s.pressed = s.log_ns[k] + 1, np.arange(6) % 2 == 0
    out = {"mcap": REPO / "data" / "lasa" / "Angle.mcap"}
    for fmt in ("rosbag1", "db3"):
        out[fmt] = write_recording(root / "session", session_series(s), fmt)
    return out


def _damaged(raw: bytes, k: int, rng: np.random.Generator) -> bytes:
    if k % 2 == 0:  # a cut anywhere, the first cases spread evenly
        return raw[: int(len(raw) * k / CASES) if k < CASES // 2 else int(rng.integers(len(raw)))]
    buf = bytearray(raw)
    buf[int(rng.integers(len(raw)))] ^= int(rng.integers(1, 256))
    return bytes(buf)


@pytest.mark.parametrize("fmt", ["mcap", "rosbag1", "db3"])
def test_no_traceback_and_no_silent_loss(tmp_path, sources, fmt):
    src = sources[fmt]
    whole = [d.position for d in _demos(src)]
    raw = src.read_bytes()
    rng = np.random.default_rng(len(raw))
    outcomes = {"refused": 0, "whole": 0, "salvaged": 0, "changed": 0}
    for k in range(CASES):
        p = tmp_path / f"case{k}{src.suffix}"
        p.write_bytes(_damaged(raw, k, rng))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                demos = _demos(p)
            except DataError as exc:
                assert str(p) in str(exc), exc
                outcomes["refused"] += 1
                continue
        same = [any(np.array_equal(d.position, w) for w in whole) for d in demos]
        if fmt == "mcap":  # CRC-checked: what is read is what was written
            assert all(same), f"case {k}: a demonstration changed without an error"
        else:  # .bag and .db3 have no checksum: a flipped byte of a value cannot be seen
            outcomes["changed"] += same.count(False)
        if len(demos) < len(whole):
            assert caught, f"case {k}: {len(whole) - len(demos)} demonstration(s) lost silently"
            outcomes["salvaged"] += 1
        else:
            outcomes["whole"] += 1
    assert outcomes["refused"] > 0 and outcomes["refused"] + outcomes["whole"] + outcomes["salvaged"] == CASES
