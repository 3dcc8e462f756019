"""How the defaults of ``experiment=own`` learn long demonstrations of one's own (issue 25).

For each of 20, 30, 45 and 60 s (seeds 0, 1, 2, 3) this writes the long Touch session of
``idmp-touch-bag BAG --seconds S --seed N`` (:func:`pipeline.datagen.touch_bag.long_session`: ONE
demonstration of several LASA strokes across the workspace, up to 0.3 m/s, at 1 kHz) into a temporary
directory, runs

    python -m pipeline experiment=own data.files=[BAG] data.button_field=grey_button progress=false
        record=false hydra.run.dir=RUN

on it -- no other override: the defaults are what is measured; ``data.button_field=grey_button`` is how a
Touch bag is read (README: "learn it"), not a setting of the method -- and prints one row per
demonstration from the run's ``score/scores.csv`` and ``simulate/summary.json``:

* the demonstration: duration (s), path length (mm) and peak speed (m/s) of the pen's motion
  (the session's, without sensor noise);
* the skill: base kernels (the DMP's ``n_params``, weights per dimension), IDMP increments, IDMP RMS and
  max deviation from the demonstration, the DMP's RMS deviation (mm);
* its execution: ``incremental_nn``'s tracking error of the path it was commanded (``rmse_m``, mm: the
  report's tracking RMSE; ``plan_rmse_m`` also charges it the press depth the plane commands) and envelope
  violations, ``pd``'s violations, the plan's time scale (``time_scale`` of the run entry, when the
  simulate stage writes one), ``incremental_nn``'s largest torque as a share of ``sim.tau_max``;
* the run's wall time (s);

and PASS or FAIL against the issue's bounds: IDMP RMS <= 0.5 mm and max <= 2 mm, ``incremental_nn``
without envelope violations and with tracking RMSE <= 0.1 mm (a FAIL names the bounds missed, by how much).

    python bench/bench_own_demos.py [--seconds 20 30 45 60] [--keep DIR]

A few minutes on two cores (the 60 s demonstration dominates).  Results are also written to
``bench/results/bench_own_demos.json``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from pipeline.datagen.touch_bag import long_session, pen_speed, write_driver_bag
from pipeline.report.advice import BOUNDS

REPO = Path(__file__).resolve().parents[1]

#: (duration s, seed) of the demonstrations.
DEMOS = {20.0: 0, 30.0: 1, 45.0: 2, 60.0: 3}
#: The issue's bounds (mm): the skill report's, kept in one place.
IDMP_RMS_MM, IDMP_MAX_MM, NN_RMSE_MM = BOUNDS.fit_rms_mm, BOUNDS.fit_max_mm, BOUNDS.tracking_rmse_mm
COLUMNS = (
    ("dur s", 6, "{:.1f}"),
    ("path mm", 8, "{:.0f}"),
    ("peak m/s", 8, "{:.3f}"),
    ("kernels", 7, "{:.0f}"),
    ("incr", 5, "{:.0f}"),
    ("IDMP rms", 8, "{:.3f}"),
    ("IDMP max", 8, "{:.3f}"),
    ("DMP rms", 8, "{:.3f}"),
    ("NN rmse", 8, "{:.4f}"),
    ("NN viol", 7, "{:.0f}"),
    ("PD viol", 7, "{:.0f}"),
    ("t scale", 7, "{:.3f}"),
    ("NN |tau|", 8, "{:.2f}"),
    ("wall s", 6, "{:.0f}"),
)


def _scores(run: Path) -> dict[tuple[str, str], float]:
    """(method, metric) -> value of the run's one case."""
    with open(run / "score" / "scores.csv", newline="") as f:
        return {(r["method"], r["metric"]): float(r["value"]) for r in csv.DictReader(f)}


def _entry(summary: dict, method: str) -> dict:
    (entry,) = (r for r in summary["runs"] if r["controller"] == method)
    return entry


def measure(seconds: float, seed: int, root: Path) -> dict[str, float | str]:
    """Write the demonstration, run the pipeline on it, and read its figures."""
    session = long_session(seconds, seed)
    bag = write_driver_bag(
        root / f"own_{seconds:g}s", session.t, session.position, session.button_t, session.button_pressed
    )
    held = session.held
    row: dict[str, float | str] = {
        "dur s": seconds,
        "path mm": float(np.linalg.norm(np.diff(session.truth[held], axis=0), axis=1).sum() * 1e3),
        "peak m/s": float(pen_speed(session.t[held], session.truth[held]).max()),
        "strokes": len(session.shapes),
    }
    run = root / f"run_{seconds:g}s"
    args = [
        sys.executable,
        "-m",
        "pipeline",
        "experiment=own",
        f"data.files=[{bag}]",
        "data.button_field=grey_button",
        "progress=false",
        "record=false",
        f"hydra.run.dir={run}",
    ]
    path = os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))
    env = dict(os.environ, PYTHONPATH=path)  # this checkout's pipeline, wherever the script runs from
    start = time.perf_counter()
    proc = subprocess.run(args, cwd=root, env=env, capture_output=True, text=True)
    row["wall s"] = time.perf_counter() - start
    if proc.returncode != 0:
        row["error"] = f"{shlex.join(args)} failed (exit {proc.returncode}):\n{proc.stderr[-3000:]}"
        return row
    s = _scores(run)
    summary = json.loads((run / "simulate" / "summary.json").read_text())
    nn = _entry(summary, "incremental_nn")
    tau_max = float(yaml.safe_load((run / ".hydra" / "config.yaml").read_text())["sim"]["tau_max"])
    tau = np.load(run / "simulate" / nn["file"])["tau"]
    row.update(
        {
            "kernels": s[("dmp", "n_params")],
            "incr": s[("idmp", "increments")],
            "IDMP rms": s[("idmp", "rmse_m")] * 1e3,
            "IDMP max": s[("idmp", "max_dev_mm")],
            "DMP rms": s[("dmp", "rmse_m")] * 1e3,
            "NN rmse": s[("incremental_nn", "rmse_m")] * 1e3,
            "NN viol": s[("incremental_nn", "envelope_violations")],
            "PD viol": s[("pd", "envelope_violations")],
            "t scale": float(nn["time_scale"]) if "time_scale" in nn else float("nan"),
            "NN |tau|": float(np.abs(tau).max() / tau_max) if tau.size else float("nan"),
            "NN completed": s[("incremental_nn", "completed")],
        }
    )
    return row


def verdict(row: dict[str, float | str]) -> str:
    """PASS, or FAIL with each bound missed and by how much."""
    if "error" in row:
        return "FAIL (the run failed)"
    missed = []
    for key, bound in (("IDMP rms", IDMP_RMS_MM), ("IDMP max", IDMP_MAX_MM), ("NN rmse", NN_RMSE_MM)):
        if not float(row[key]) <= bound:
            missed.append(f"{key} {float(row[key]):.3g} > {bound:g} mm (x{float(row[key]) / bound:.1f})")
    if float(row["NN viol"]) != 0:
        missed.append(f"NN viol {float(row['NN viol']):.0f} > 0")
    if float(row["NN completed"]) != 1:
        missed.append("NN did not complete")
    return "PASS" if not missed else "FAIL: " + "; ".join(missed)


def _cell(row: dict, name: str, width: int, fmt: str) -> str:
    value = row.get(name)
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return f"{'-':>{width}}"
    return f"{fmt.format(value):>{width}}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--seconds", type=float, nargs="+", default=list(DEMOS), help="durations to run (of 20 30 45 60)"
    )
    parser.add_argument("--keep", type=Path, default=None, help="write bags and runs here, and keep them")
    args = parser.parse_args(argv)
    unknown = set(args.seconds) - set(DEMOS)
    if unknown:
        parser.error(f"--seconds: {sorted(unknown)} not among {list(DEMOS)}")
    load = os.getloadavg()[0]
    if load > 0.5:
        # Other processes on the cores slow the runs: the wall times say so next to the figures.
        print(f"warning: 1-min load average is {load:.2f} before the benchmark on {os.cpu_count()} CPUs")
    print(
        f"bounds: IDMP rms <= {IDMP_RMS_MM} mm, IDMP max <= {IDMP_MAX_MM} mm, incremental_nn rmse <= "
        f"{NN_RMSE_MM} mm and no envelope violation (mm unless named; |tau| as a share of sim.tau_max)"
    )
    print("  ".join(f"{name:>{width}}" for name, width, _ in COLUMNS) + "  verdict")
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_own_demos_") as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        for seconds in args.seconds:
            row = measure(seconds, DEMOS[seconds], root)
            row["verdict"] = verdict(row)
            rows.append(row)
            print("  ".join(_cell(row, *c) for c in COLUMNS) + f"  {row['verdict']}", flush=True)
            if "error" in row:
                print(row["error"], file=sys.stderr)
    out = REPO / "bench" / "results" / "bench_own_demos.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    clean = [{k: (None if isinstance(v, float) and np.isnan(v) else v) for k, v in r.items()} for r in rows]
    out.write_text(json.dumps({"rows": clean, "load_before": load, "cpus": os.cpu_count()}, indent=2) + "\n")
    # FAIL rows are figures, as in the other benchmarks; a run that did not finish is an error
    return 1 if any("error" in r for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
