"""Shared builders for the data-layer tests (not a conftest: that file belongs to others)."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.logs.haptic_log import HapticLog, Topics
from pipeline.logs.writer import write_log

T0 = 1_700_000_000_000_000_000
REPO = Path(__file__).resolve().parents[1]


def synthetic_log(
    n: int = 1500, rate: float = 1000.0, *, seed: int = 0, force: bool = True, joints: bool = True
) -> HapticLog:
    """A log with every field filled: smooth motion plus noise, two button presses."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate
    pos = np.column_stack([0.05 * np.sin(t), 0.03 * np.cos(2 * t), 0.01 * t]) + rng.normal(0, 1e-5, (n, 3))
    return HapticLog(
        path="synthetic",
        t=t,
        position=pos,
        force=rng.normal(0, 1, (n, 3)) if force else None,
        joints=rng.normal(0, 1, (n, 3)) if joints else None,
        joint_names=("waist", "shoulder", "elbow") if joints else (),
        button_t=np.array([0.1, 0.6, 0.8, 1.3]),
        button_pressed=np.array([True, False, True, False]),
        topics_found={},
        time_origin_ns=T0,
    )


#: Every topic the writer can fill: pose, button, wrench and joints.
ALL_TOPICS = Topics(wrench="/phantom/wrench", joints="/phantom/joint_states")


def write_cdr_file(path: Path) -> Path:
    """``path`` made a CDR log of :func:`synthetic_log` on :data:`ALL_TOPICS` (the tests' good file)."""
    write_log(path, synthetic_log(), ALL_TOPICS)
    return path


def assert_same_log(a: HapticLog, b: HapticLog, *, force: bool = True, joints: bool = True) -> None:
    """``b`` has ``a``'s samples: times to 1e-12 s, positions (and force, joints) exactly."""
    assert_allclose(a.t, b.t, rtol=0, atol=1e-12)
    assert_array_equal(a.position, b.position)
    assert_allclose(a.button_t, b.button_t, rtol=0, atol=1e-12)
    assert_array_equal(a.button_pressed, b.button_pressed)
    assert a.time_origin_ns == b.time_origin_ns
    if force:
        assert_array_equal(a.force, b.force)
    if joints:
        assert_array_equal(a.joints, b.joints)
        assert a.joint_names == b.joint_names


def record_offsets(raw: bytes) -> list[tuple[int, int, int]]:
    """(offset, opcode, length) of every top-level MCAP record, parsed by hand."""
    out, pos = [], 8
    while pos + 9 <= len(raw) - 8:
        op = raw[pos]
        (length,) = struct.unpack_from("<Q", raw, pos + 1)
        out.append((pos, op, length))
        pos += 9 + length
        if op == 0x02:  # footer
            break
    return out


def first_offset(raw: bytes, opcode: int) -> int:
    return next(o for o, op, _ in record_offsets(raw) if op == opcode)


def motion_profile(t: np.ndarray, t0: float, t1: float, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rest at a, minimum-jerk to b over [t0, t1], rest at b."""
    u = np.clip((t - t0) / (t1 - t0), 0, 1)
    s = u**3 * (10 - 15 * u + 6 * u**2)
    return a + np.outer(s, b - a)
