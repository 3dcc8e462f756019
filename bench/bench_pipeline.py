"""Benchmark of the Hydra pipeline as a user runs it.

1. ``python -m pipeline stage=all`` for the default experiment: wall time and peak memory (the maximum
   resident set size of the child, ``resource.getrusage(RUSAGE_CHILDREN)``).  Targets: < 60 s, < 1.5 GB.

The sweep's speed-up (joblib against serial) is measured by ``bench/bench_speed.py``.

    python bench/bench_pipeline.py

Results are also written to ``bench/results/bench_pipeline.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _run(args: list[str]) -> tuple[float, int]:
    """Wall seconds, and peak RSS (bytes) of the largest child so far: the first call measures its own."""
    env = dict(
        os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH", "")]))
    )
    start = time.perf_counter()
    proc = subprocess.run(args, cwd=REPO, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(f"{shlex.join(args)} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}")
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss  # KiB on Linux; max over children so far
    return wall, peak * 1024


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.parse_args(argv)
    load = os.getloadavg()[0]
    if load > 0.5:
        # Other processes on the cores slow the run: say so next to the figure instead of hiding it.
        print(f"warning: 1-min load average is {load:.2f} before the benchmark on {os.cpu_count()} CPUs")
    py = [sys.executable, "-m", "pipeline"]
    results: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="bench_pipeline_") as tmp:
        wall, peak = _run([*py, "stage=all", f"run_root={tmp}/runs", "progress=false"])
        results.update(default_stage_all_s=wall, default_peak_rss_mb=peak / 2**20)
        print(
            f"stage=all (default experiment): {wall:.2f} s, peak RSS {peak / 2**20:.0f} MiB"
            f"  [targets < 60 s, < 1536 MiB]"
        )
    out = REPO / "bench" / "results" / "bench_pipeline.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    results.update(load_before=load, load_after=os.getloadavg()[0])
    out.write_text(json.dumps({**results, "cpus": os.cpu_count()}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
