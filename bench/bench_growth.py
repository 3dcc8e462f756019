"""IDMP growth against its yardstick: 0 -> 30 increments beside 30 rollouts of the same skill.

Every increment of Algorithm 1 is a Lemma 1 update of the current block plus one stop-criterion
rollout, so 30 increments should cost about 30 rollouts plus small updates. Per LASA shape (its
first demonstration, 1000 samples) this times, best of ``--repeats``, in the same process,

* growth: ``IDMP(DMP(5).fit(t, x), max_increments=30, tol=None).fit(t, x)`` (the DMP fitted
  beforehand, as in ``bench_lasa.py``), and
* 30 rollouts: ``skill.at(m).rollout(t, x0=x[0], g=x[-1], tau=t[-1], forcing_values=None)`` for
  ``m = 1..30`` of the grown skill (each evaluates its forcing term, which growth has already),

and prints their medians over the shapes, the ratio of those, and the targets: growth <= 15 ms
per shape, or <= 1.5x the 30 rollouts.

Growth's own stop-criterion rollouts do less than the yardstick's, which the output says: they
reuse the forcing term growth has computed on the grid for the Lemma 1 update, and with
``tol=None`` (no stop decision waits for them) they are integrated together after the updates.
Two more rows, not in the targets, show what that is worth: growth with a tolerance it never
reaches (its rollouts one per increment), and the 30 rollouts given their forcing values
(``forcing_values=``, the integration alone).

Run: ``.venv/bin/python bench/bench_growth.py [--shapes N] [--repeats R]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from bench_lasa import lasa_shapes  # bench/ is on sys.path: this script's own directory
from threadpoolctl import threadpool_info, threadpool_limits

import idmp
from idmp import DMP, IDMP
from idmp.phase import phase

INCREMENTS = 30
TARGET_MS = 15.0
TARGET_RATIO = 1.5


def best_of(call, repeats: int) -> tuple[object, float]:
    """Result of ``call()`` and its shortest wall time over ``repeats`` calls, seconds.

    The minimum, not the median: what is measured is the code's cost, and anything slower is other
    load on the machine.
    """
    result, best = None, np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        result = call()
        best = min(best, time.perf_counter() - start)
    return result, best


def time_shape(t: np.ndarray, x: np.ndarray, repeats: int) -> tuple[float, float, float, float]:
    """(growth, 30 rollouts, growth with a tolerance, 30 rollouts given the forcing values) of one
    demonstration, seconds, best of ``repeats`` each."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", idmp.DegenerateGoalWarning)
        base = DMP(5).fit(t, x)
    skill, grow_s = best_of(lambda: IDMP(base, max_increments=INCREMENTS, tol=None).fit(t, x), repeats)

    def rollouts(forcing: list | None = None):
        for m in range(1, skill.n_increments_ + 1):
            values = None if forcing is None else forcing[m - 1]
            skill.at(m).rollout(t, x0=x[0], g=x[-1], tau=t[-1], forcing_values=values)

    _, rollouts_s = best_of(rollouts, repeats)
    # A tolerance growth never reaches: the same 30 increments, with a stop decision after each.
    tol = 1e-12 * float(skill.errors_.min())
    stopping, stopping_s = best_of(lambda: IDMP(base, max_increments=INCREMENTS, tol=tol).fit(t, x), repeats)
    assert stopping.n_increments_ == INCREMENTS
    s = phase(t - t[0], t[-1] - t[0], base.o)
    forcing = [skill.at(m).forcing(s) for m in range(1, skill.n_increments_ + 1)]
    _, given_s = best_of(lambda: rollouts(forcing), repeats)
    return grow_s, rollouts_s, stopping_s, given_s


def blas_summary() -> str:
    """The BLAS libraries loaded and their thread counts, as seen inside the limits."""
    libs = [i for i in threadpool_info() if i["user_api"] == "blas"]
    parts = [
        f"{i['internal_api']} {i['version']} ({i.get('architecture', '?')}) x{i['num_threads']}" for i in libs
    ]
    return ", ".join(parts) or "none found"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shapes", type=int, default=None, help="first N LASA shapes only (default: all 30)")
    parser.add_argument("--repeats", type=int, default=3, help="timing repeats per call (best is kept)")
    args = parser.parse_args(argv)

    shapes = lasa_shapes()
    names = list(shapes)[: args.shapes or None]
    grow, roll, stopping, given = [], [], [], []
    # Small matrices (1000 x <= 35): BLAS threads only contend, as in bench_lasa.py and the pipeline.
    with threadpool_limits(limits=1, user_api="blas"):
        blas = blas_summary()
        for i, name in enumerate(names):
            t, x = shapes[name][0]
            g, r, st, gi = time_shape(t, x, args.repeats)
            grow.append(g)
            roll.append(r)
            stopping.append(st)
            given.append(gi)
            print(f"\r{i + 1}/{len(names)} shapes", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)

    grow_ms, roll_ms = np.median(grow) * 1e3, np.median(roll) * 1e3
    ratio = grow_ms / roll_ms
    per_shape = float(np.median(np.asarray(grow) / np.asarray(roll)))
    verdict = lambda ok: "PASS" if ok else "FAIL"  # noqa: E731
    coretype = os.environ.get("OPENBLAS_CORETYPE")
    print(
        f"IDMP growth 0 -> {INCREMENTS} increments, median over {len(names)} LASA shapes "
        f"(best of {args.repeats}; idmp at {Path(idmp.__file__).parent})"
    )
    print(
        f"machine: {os.cpu_count()} CPUs, numpy {np.__version__}, BLAS single-threaded [{blas}]"
        + (f", OPENBLAS_CORETYPE={coretype}" if coretype else "")
        + f", load average {os.getloadavg()[0]:.2f}"
    )
    rows = [
        (f"growth 0 -> {INCREMENTS}", f"{grow_ms:8.2f} ms"),
        (f"{INCREMENTS} rollouts of the grown skill", f"{roll_ms:8.2f} ms"),
        ("ratio of the two", f"{ratio:8.2f}    (median of the per-shape ratios {per_shape:.2f})"),
    ]
    ok_ms, ok_ratio = grow_ms <= TARGET_MS, ratio <= TARGET_RATIO
    rows += [
        (f"target: growth <= {TARGET_MS:g} ms", f"{verdict(ok_ms):>8}"),
        (f"target: ratio <= {TARGET_RATIO:g}", f"{verdict(ok_ratio):>8}"),
        ("target: either", f"{verdict(ok_ms or ok_ratio):>8}"),
    ]
    for label, value in rows:
        print(f"  {label:<34}{value}")
    print("not in the targets:")
    stopping_ms, given_ms = np.median(stopping) * 1e3, np.median(given) * 1e3
    rows = [
        ("growth with a tolerance", f"{stopping_ms:8.2f} ms  (never reached: a rollout per increment)"),
        ("30 rollouts given the forcing", f"{given_ms:8.2f} ms  (forcing_values=: integration only)"),
    ]
    for label, value in rows:
        print(f"  {label:<34}{value}")
    print(
        "note: growth's stop-criterion rollouts reuse the forcing term it computed on the grid for the\n"
        "  Lemma 1 update (the 30 rollouts above evaluate theirs), and with tol=None they are integrated\n"
        "  together after the updates"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
