"""How fast the pipeline sweeps: every figure against its reference, measured in one run, as ratios.

1. ``simulate`` of ``experiment=accuracy`` with 2 worker processes against 1 (``jobs=2`` / ``jobs=1``),
   and that both give the same ``scores.csv``, byte for byte;
2. ``experiment=accuracy stage=all`` end to end against the same command on the commit before the
   speed work (``--baseline``, checked out into a temporary directory), run back to back;
3. a 4-variant joblib sweep of experiment 1 (``hydra/launcher=joblib hydra.launcher.n_jobs=2``) against
   the same sweep run serially on one core (basic launcher, ``jobs=1``); see :data:`SWEEP`.

The real-time factor of the control loop against bare stepping is ``bench/bench_sim.py``'s, growth
against 30 rollouts ``bench/bench_growth.py``'s; ``make bench`` runs all of them.  This shared machine's
speed varies by the hour, so only ratios of runs made back to back mean anything.

    python bench/bench_speed.py                    # everything (about 15 minutes on 2 cores)
    python bench/bench_speed.py --skip-baseline    # without item 2
    python bench/bench_speed.py --sweep-only       # item 3 alone (--small-sweep: of experiment 3)
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: The last commit before the speed work (stages serial, the loop as it was).
BASELINE = "5cbd46f"
#: Four variants of experiment 1 (the issue's case: a user sweeping variants of the accuracy
#: experiment), each ~70 s on one core.  A sweep's fixed cost -- the launcher's start-up, every worker's
#: imports and compilations, ~5 s -- is paid once in a serial sweep and once per worker in a parallel
#: one, so with 2 workers variants of ~10 s cannot reach 1.8x however fast the stages are:
#: ``--small-sweep`` measures that case (four variants of experiment 3, ~12 s each).
SWEEP = "experiment=accuracy idmp.max_increments=20,30 sim.model_error=0.1,0.2"
SMALL_SWEEP = "experiment=obstacle idmp.max_increments=10,20 dmp.n_kernels=10,20"


def _run(args: list[str], cwd: Path = REPO) -> float:
    env = dict(os.environ, PYTHONPATH=str(cwd), MPLBACKEND="Agg")
    start = time.perf_counter()
    proc = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"{shlex.join(args)} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}")
    return time.perf_counter() - start


def _stage_seconds(run_dir: Path, stage: str) -> float:
    return float(json.loads((run_dir / stage / "done.json").read_text())["duration_s"])


def _line(what: str, value: float, target: float) -> str:
    verdict = "PASS" if value >= target else "FAIL"
    return f"{what:<58} {value:6.2f}x   target >= {target:g}x   {verdict}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", default=BASELINE, help="commit to compare stage=all with")
    parser.add_argument("--skip-baseline", action="store_true")
    parser.add_argument("--skip-sweep", action="store_true")
    parser.add_argument("--small-sweep", action="store_true", help="the sweep of ~12 s variants")
    parser.add_argument("--sweep-only", action="store_true", help="only the sweep (item 3)")
    args = parser.parse_args(argv)
    py = [sys.executable, "-m", "pipeline", "progress=false"]
    lines, results = [], {}
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}, {time.strftime('%Y-%m-%d %H:%M')}")
    with tempfile.TemporaryDirectory(prefix="bench_speed_") as tmp:
        root = Path(tmp)
        if not args.sweep_only:
            walls = {}
            for jobs in (1, 2):
                out = root / f"jobs{jobs}"
                walls[jobs] = _run(
                    [*py, "stage=all", "experiment=accuracy", f"jobs={jobs}", f"run_dir={out}"]
                )
                results[f"accuracy_jobs{jobs}_simulate_s"] = _stage_seconds(out, "simulate")
                results[f"accuracy_jobs{jobs}_stage_all_s"] = walls[jobs]
            same = (root / "jobs1" / "scores.csv").read_bytes() == (
                root / "jobs2" / "scores.csv"
            ).read_bytes()
            ratio = results["accuracy_jobs1_simulate_s"] / results["accuracy_jobs2_simulate_s"]
            results.update(accuracy_simulate_speedup=ratio, accuracy_same_scores=same)
            lines.append(
                _line(
                    f"simulate, accuracy, 2 workers vs 1 ({'same' if same else 'DIFFERENT'} scores.csv)",
                    ratio,
                    1.7,
                )
            )
            if not args.skip_baseline:
                base = root / "baseline"
                subprocess.run(
                    ["git", "-C", str(REPO), "worktree", "add", "--detach", str(base), args.baseline],
                    check=True,
                    capture_output=True,
                )
                try:
                    before = _run(
                        [*py, "stage=all", "experiment=accuracy", f"run_dir={root / 'before'}"], cwd=base
                    )
                    after = _run([*py, "stage=all", "experiment=accuracy", f"run_dir={root / 'after'}"])
                finally:
                    subprocess.run(
                        ["git", "-C", str(REPO), "worktree", "remove", "--force", str(base)], check=False
                    )
                results.update(accuracy_before_s=before, accuracy_after_s=after)
                lines.append(
                    _line(
                        f"stage=all, accuracy: {before:.0f} s at {args.baseline} -> {after:.0f} s",
                        before / after,
                        2.5,
                    )
                )
        if not args.skip_sweep:
            common = [
                *py[:3],
                "-m",
                *shlex.split(SMALL_SWEEP if args.small_sweep else SWEEP),
                "progress=false",
                "adopt=false",
                f"run_root={root}/runs",
            ]
            serial = _run([*common, "jobs=1", f"hydra.sweep.dir={root}/serial"])
            parallel = _run(
                [
                    *common,
                    "hydra/launcher=joblib",
                    "hydra.launcher.n_jobs=2",
                    f"hydra.sweep.dir={root}/joblib",
                ]
            )
            results.update(sweep_serial_s=serial, sweep_joblib2_s=parallel)
            lines.append(
                _line(
                    f"4-variant {'small ' if args.small_sweep else ''}sweep: serial {serial:.0f} s, "
                    f"joblib n_jobs=2 {parallel:.0f} s",
                    serial / parallel,
                    1.8,
                )
            )
    print("\n".join(lines))
    out = REPO / "bench" / "results" / "bench_speed.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({**results, "cpus": os.cpu_count()}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
