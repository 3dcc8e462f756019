"""``python -m pipeline.tools.compare <sweep dir>``: one table and one figure across the variants of a sweep.

Every variant directory under ``<sweep dir>`` that holds a ``scores.csv`` contributes; its parameters are
read from Hydra's record of its overrides (``.hydra/overrides.yaml``), so they do not depend on how the
directory is named.  The *swept* parameters are those whose value differs between variants.

Writes into ``<sweep dir>`` (or ``--out``):

``compare.csv``   every score row of every variant, with one column per swept parameter (tidy)
``compare.md``    Markdown: the chosen metric, mean over cases, one row per variant, one column per method
``compare.png``   the chosen metric (mean over cases) against the first swept parameter, one line per
                  method and value of the other swept parameters
``compare.rrd``   the rerun recording of every variant side by side, each under
                  ``/variants/<its swept overrides>`` (:mod:`pipeline.viz.compare_recording`); not with
                  ``--no-recording``

and prints the Markdown table.

Example::

    python -m pipeline.tools.compare multirun/2026-12-13/23-40-00 --metric mse_mm2
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

import pandas as pd
import yaml

from pipeline.contracts.scores import CHARTED, SCORES
from pipeline.runtime.cli import argument_parser
from pipeline.runtime.rundir import NON_RESULT_KEYS
from pipeline.viz import compare_recording


def _overrides(variant: Path) -> dict[str, str]:
    path = variant / ".hydra" / "overrides.yaml"
    if not path.exists():
        return {}
    out: dict[str, str] = {}
    for item in yaml.safe_load(path.read_text()) or []:
        key, _, value = str(item).lstrip("+~").partition("=")
        if key not in NON_RESULT_KEYS and not key.startswith("hydra"):
            out[key] = value
    return out


def variants(sweep: Path) -> tuple[dict[Path, dict[str, str]], list[str]]:
    """Every variant's run directory with its overrides (sorted by directory); and the swept parameters."""
    dirs = sorted(p.parent for p in sweep.rglob(SCORES) if p.parent.name != "score")
    if not dirs:
        raise FileNotFoundError(f"no {SCORES} under {sweep}: run the sweep (with stage=all or score) first")
    params = {v: _overrides(v) for v in dirs}
    keys = sorted({k for p in params.values() for k in p})
    swept = [k for k in keys if len({p.get(k) for p in params.values()}) > 1]
    return params, swept


def variant_names(sweep: Path, params: dict[Path, dict[str, str]], swept: list[str]) -> dict[Path, str]:
    """Each variant's name: its swept overrides, ``key=value`` joined by commas (a variant without one of
    them leaves it out); its directory under ``sweep`` if that leaves two alike or nothing at all."""
    names = {v: ",".join(f"{k}={p[k]}" for k in swept if k in p) for v, p in params.items()}
    counts = Counter(names.values())
    where = {v: v.name if v == sweep else v.relative_to(sweep).as_posix() for v in params}
    return {v: name if name and counts[name] == 1 else where[v] for v, name in names.items()}


def collect(sweep: Path) -> tuple[pd.DataFrame, list[str]]:
    """All variants' scores with their parameters; and the names of the swept parameters."""
    params, swept = variants(sweep)
    frames = []
    for v in params:
        df = pd.read_csv(v / SCORES)
        df.insert(0, "variant", str(v.relative_to(sweep)))
        for k in swept:
            df[k] = _numeric(params[v].get(k))
        frames.append(df)
    return pd.concat(frames, ignore_index=True), swept


def _numeric(value: str | None) -> object:
    if value is None:
        return None
    try:
        number = float(value)
    except ValueError:
        return value
    return int(number) if number.is_integer() and "." not in value else number


def _sort_key(value: str | None) -> tuple[int, float, str]:
    """Missing values first, then numbers by value, then the other values by name."""
    if value is None:
        return (0, 0.0, "")
    number = _numeric(value)
    return (1, float(number), "") if isinstance(number, (int, float)) else (2, 0.0, str(value))


def summary(df: pd.DataFrame, swept: list[str], metric: str) -> pd.DataFrame:
    """Mean of ``metric`` over cases: one row per variant, one column per method."""
    sel = df[df["metric"] == metric]
    if sel.empty:
        raise ValueError(f"metric {metric!r} not in the scores; there are {sorted(df['metric'].unique())}")
    index = swept or ["variant"]
    table = sel.pivot_table(index=index, columns="method", values="value", aggfunc="mean")
    return table.sort_index()


def to_markdown(table: pd.DataFrame) -> str:
    """A pipe table (pandas' ``to_markdown`` needs ``tabulate``, which is not a dependency)."""
    flat = table.reset_index()
    cell = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    lines = ["| " + " | ".join(map(str, flat.columns)) + " |", "|" + "---|" * len(flat.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in flat.itertuples(index=False)]
    return "\n".join(lines)


def plot(table: pd.DataFrame, swept: list[str], metric: str, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    flat = table.reset_index()
    x = swept[0] if swept else "variant"
    others = swept[1:]
    groups = list(flat.groupby(others)) if others else [((), flat)]
    # One colour per method, one line style per value of the other swept parameters.
    colours = {m: f"C{i % 10}" for i, m in enumerate(table.columns)}
    styles = ["-", "--", ":", "-."]
    for g, (key, group) in enumerate(groups):
        key = key if isinstance(key, tuple) else (key,)
        label_rest = ", ".join(f"{k}={v}" for k, v in zip(others, key))
        group = group.sort_values(x)
        for method in table.columns:
            label = method + (f" ({label_rest})" if label_rest else "")
            xs = group[x].astype(str) if x == "variant" else group[x]
            ax.plot(
                xs,
                group[method],
                marker="o",
                color=colours[method],
                linestyle=styles[g % len(styles)],
                label=label,
            )
    ax.set_xlabel(x)
    ax.set_ylabel(f"{metric} (mean over cases)")
    if metric.endswith(("mm2", "_mm", "_m")):
        ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def record(sweep: Path, metric: str, markdown: str, path: Path) -> Path:
    """``compare.rrd``: every variant of ``sweep`` under its own entity subtree, named by its swept
    overrides (:func:`variant_names`), the chosen ``metric`` charted besides the default ones."""
    params, swept = variants(sweep)
    names = variant_names(sweep, params, swept)
    # in the summary table's order (numbers as numbers), which is also the order of their colours
    ordered = sorted(params, key=lambda v: [_sort_key(params[v].get(k)) for k in swept] + [str(v)])
    listed = [compare_recording.Variant(names[v], v) for v in ordered]
    metrics = [*CHARTED, metric]
    return compare_recording.write(path, listed, markdown, f"compare {sweep}", metrics)


def compare(
    sweep: Path, metric: str = "mse_mm2", out: Path | None = None, recording: bool = True
) -> dict[str, Path]:
    """Gather, tabulate, plot and (``recording``) write ``compare.rrd``; returns the written files."""
    out = out or sweep
    df, swept = collect(sweep)
    table = summary(df, swept, metric)
    files = {"csv": out / "compare.csv", "md": out / "compare.md", "png": out / "compare.png"}
    out.mkdir(parents=True, exist_ok=True)
    df.to_csv(files["csv"], index=False)
    markdown = (
        f"### {metric}, mean over cases ({df['variant'].nunique()} variants)\n\n" + to_markdown(table) + "\n"
    )
    files["md"].write_text(markdown, encoding="utf-8")
    plot(table, swept, metric, files["png"])
    if recording:
        files["rrd"] = record(sweep, metric, markdown, out / compare_recording.COMPARE_RRD)
    print(markdown)
    return files


def main(argv: list[str] | None = None) -> int:
    parser = argument_parser("pipeline.tools.compare", __doc__)
    parser.add_argument(
        "sweep", type=Path, help="a sweep directory (multirun/<date>/<time>) or any parent of run dirs"
    )
    parser.add_argument(
        "--metric", default="mse_mm2", help="metric of scores.csv to tabulate and plot (default mse_mm2)"
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="where to write (default: the sweep directory)"
    )
    parser.add_argument(
        "--no-recording",
        dest="recording",
        action="store_false",
        help=f"do not write {compare_recording.COMPARE_RRD} (the variants side by side in rerun)",
    )
    args = parser.parse_args(argv)
    try:
        files = compare(args.sweep, args.metric, args.out, args.recording)
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for kind, path in files.items():
        print(f"wrote {kind}: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
