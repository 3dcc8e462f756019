"""Benchmark of the Hydra pipeline as a user runs it.

1. ``python -m pipeline stage=all`` for the default experiment: wall time and peak memory (the maximum
   resident set size of the child, ``resource.getrusage(RUSAGE_CHILDREN)``).  Targets: < 60 s, < 1.5 GB.
2. A 4-variant sweep run serially (basic launcher) and with ``hydra/launcher=joblib
   hydra.launcher.n_jobs=2``; prints the speed-up (target >= 1.6x on 2 cores).  ``adopt=false`` so both
   compute every stage of every variant (with adoption the serial sweep would reuse the artifacts of
   variants sharing ``dmp``, which measures the cache, not the launcher).

    python bench/bench_pipeline.py              # both
    python bench/bench_pipeline.py --skip-sweep
    python bench/bench_pipeline.py --sweep 'experiment=quick idmp.max_increments=10,20 dmp.n_kernels=10,20'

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
# The sweep's work must dominate interpreter and worker start-up (~2.5 s each) for a launcher to be
# measured: experiment 2 (multi-style growth and 20 simulated executions), 2 x 2 variants of ~7 s each.
DEFAULT_SWEEP = "experiment=letters idmp.max_increments=10,20 dmp.n_kernels=10,20"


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
    parser.add_argument("--sweep", default=DEFAULT_SWEEP, help="overrides of the 4-variant sweep")
    parser.add_argument("--skip-sweep", action="store_true")
    parser.add_argument(
        "--repeat", type=int, default=2, help="sweep timings: best of N (a shared machine is noisy)"
    )
    args = parser.parse_args(argv)
    load = os.getloadavg()[0]
    if load > 0.5:
        # Other processes on the cores: the parallel sweep cannot get two free cores, so the speed-up is
        # understated; say so next to the figure instead of hiding it.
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
        if not args.skip_sweep:
            sweep = shlex.split(args.sweep)
            common = [*py, "-m", *sweep, f"run_root={tmp}/runs", "progress=false", "adopt=false"]
            serial = min(_run([*common, f"hydra.sweep.dir={tmp}/serial{i}"])[0] for i in range(args.repeat))
            parallel = min(
                _run(
                    [
                        *common,
                        "hydra/launcher=joblib",
                        "hydra.launcher.n_jobs=2",
                        f"hydra.sweep.dir={tmp}/joblib{i}",
                    ]
                )[0]
                for i in range(args.repeat)
            )
            n = sum(1 for p in Path(tmp, "joblib0").rglob("scores.csv") if p.parent.name != "score")
            results.update(
                sweep_variants=n,
                sweep_serial_s=serial,
                sweep_joblib2_s=parallel,
                sweep_speedup=serial / parallel,
            )
            print(
                f"sweep of {n} variants ({args.sweep}): serial {serial:.2f} s, "
                f"joblib n_jobs=2 {parallel:.2f} s, "
                f"speed-up {serial / parallel:.2f}x  [target >= 1.6x]"
            )
    out = REPO / "bench" / "results" / "bench_pipeline.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    results.update(load_before=load, load_after=os.getloadavg()[0])
    out.write_text(json.dumps({**results, "cpus": os.cpu_count()}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
