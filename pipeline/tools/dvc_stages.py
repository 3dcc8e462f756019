"""``python -m pipeline.tools.dvc_stages [--check]``: write ``dvc.yaml`` from the stage registry.

The stage list, each stage's needs, config sections and code come from :mod:`pipeline.registry` and
:func:`pipeline.runtime.code_digest.module_files`, so ``dvc.yaml`` cannot drift from the pipeline: ``--check``
exits 1 when the committed file differs from what this writes (a test runs it).
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

from pipeline import registry
from pipeline.contracts import report, scores
from pipeline.runtime.cli import argument_parser
from pipeline.runtime.code_digest import module_files

REPO = Path(__file__).resolve().parents[2]
RUN = "runs/dvc"
HEADER = """\
# Written by `python -m pipeline.tools.dvc_stages` from the stage registry (pipeline/registry.py): do not
# edit.
# Every stage runs the Hydra app on the composed params.yaml (params_file=params.yaml), in one fixed run
# directory (run_dir=runs/dvc):
#   dvc repro                                   # runs what is out of date
#   dvc exp run -S idmp.max_increments=20       # DVC recomposes conf/ into params.yaml, then repro
# `dvc exp run -S` writes params.yaml only with Hydra composition enabled in .dvc/config:
#   dvc config hydra.enabled true               # config_dir conf, config_name config (the defaults)
# The schema (pipeline/config.py) reaches DVC's composition through hydra_plugins/idmp_pipeline.
"""


def _code(module: str) -> list[str]:
    return [str(p.relative_to(REPO)) for p in module_files(module)]


def _demos() -> dict:
    # data/ is committed to git; regenerating it is deterministic and offline, so the outputs are not
    # cached (cache: false): DVC only checks they match what the generator writes.
    data = registry.BY_NAME["ingest"].data_deps
    return {
        "cmd": "python -m pipeline.datagen.make_data --out data",
        "deps": _code("pipeline.datagen.make_data"),
        "outs": [{d: {"cache": False}} for d in (*data, "data/json_example")],
    }


def _stage(stage: registry.Stage) -> dict:
    entry: dict = {"cmd": f"${{app}} stage={stage.name}"}
    entry["deps"] = [
        *stage.data_deps,
        *(f"${{run}}/{n}" for n in stage.spec.needs),
        *_code(stage.spec.module),
    ]
    if stage.spec.sections:
        entry["params"] = list(stage.spec.sections)
    entry["outs"] = [f"${{run}}/{stage.name}"]
    if stage.name == "score":
        entry["outs"].append({f"${{run}}/{scores.SCORES}": {"cache": False}})
        entry["metrics"] = [{f"${{run}}/{scores.METRICS}": {"cache": False}}]
    if stage.name == "report":
        entry["outs"].append({f"${{run}}/{report.REPORT}": {"cache": False}})
    return entry


def render() -> str:
    doc = {
        "vars": [
            {"run": RUN},
            {"app": f"python -m pipeline params_file=params.yaml run_dir={RUN} progress=false"},
        ],
        "stages": {"demos": _demos(), **{s.name: _stage(s) for s in registry.STAGES}},
        # The growth curve of every case (a file inside the grow_idmp stage's output).
        "plots": [{f"{RUN}/grow_idmp/errors.csv": {"x": "increment"}}],
    }
    return HEADER + yaml.safe_dump(doc, sort_keys=False, width=110)


def main(argv: list[str] | None = None) -> int:
    parser = argument_parser("pipeline.tools.dvc_stages", __doc__)
    parser.add_argument("--check", action="store_true", help="exit 1 if dvc.yaml is not what this writes")
    parser.add_argument("--out", type=Path, default=REPO / "dvc.yaml", help="the file (default: the repo's)")
    args = parser.parse_args(argv)
    text = render()
    if args.check:
        current = args.out.read_text(encoding="utf-8") if args.out.exists() else ""
        if current != text:
            print(f"{args.out} is out of date: run python -m pipeline.tools.dvc_stages", file=sys.stderr)
            return 1
        return 0
    args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
