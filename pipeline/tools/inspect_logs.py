"""``python -m pipeline.tools.inspect_logs FILES... [OVERRIDES...]``: what is in a recording, and what ingest
would cut.

What a user runs first on a new bag, like ``ros2 bag info`` but about demonstrations:

* the container (format, files, duration) and every topic with its type, message count, rate and
  the offset of its header stamps from the log time (a driver stamping with the device's own clock
  shows up here, seconds or years away);
* the demonstrations the current configuration would cut from it (button or motion onset), with
  their times on the log clock and sample counts, and which ``data.demos`` keeps;
* one figure per recording: the pen-tip position over log time with the demonstrations shaded and
  the button state, and the path seen from above.

``FILES`` are what ``data.files`` takes (files, rosbag2 directories, globs); ``OVERRIDES`` are the
pipeline's own (``data=bags``, ``data.topics.pose=/touch/pose``, ``data.button_field=grey``), so
the cut shown is the one ``python -m pipeline`` with the same overrides makes.

Exit status 2 when the configuration cuts no demonstration at all from the recordings (the run would be
refused at ingest): the report is printed as usual, and its last line, on stderr, says why for each
recording and which key to look at.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

from pipeline.figures.log_overview import log_overview
from pipeline.logs.bags import open_bag
from pipeline.logs.haptic_log import HapticLog
from pipeline.logs.shapes import stamp_ns
from pipeline.logs.sources import Recording, expand
from pipeline.logs.stream import BagData, TopicStream
from pipeline.processing import segment
from pipeline.processing.data_section import read_recording
from pipeline.runtime.cli import argument_parser
from pipeline.runtime.errors import DataError

CONF = Path(__file__).resolve().parents[2] / "conf"
#: Messages decoded per topic to measure its clock offset (evenly spread): enough for a median.
OFFSET_SAMPLES = 200


@dataclass(frozen=True)
class TopicInfo:
    """One line of the topic table."""

    topic: str
    msgtype: str
    count: int
    rate_hz: float
    offset_s: float | None  # median header stamp - log time; None without a header


def compose_config(overrides: list[str]) -> DictConfig:
    """The pipeline's configuration with ``overrides``, as ``python -m pipeline`` composes it."""
    with initialize_config_dir(str(CONF), version_base=None):
        return compose("config", overrides=overrides)


def _stamp_ns(msg: object) -> int | None:
    """The message's header stamp (a TFMessage's: its first transform's), or None without a header."""
    header = getattr(msg, "header", None)
    if header is None:
        transforms = getattr(msg, "transforms", None)
        header = getattr(transforms[0], "header", None) if transforms else None
    return None if getattr(header, "stamp", None) is None else stamp_ns(header)


def topic_info(stream: TopicStream) -> TopicInfo:
    """Count, rate and clock offset of one topic (the offset from a spread of its messages)."""
    n = len(stream)
    span = (int(stream.log_time.max()) - int(stream.log_time.min())) * 1e-9 if n > 1 else 0.0
    rate = (n - 1) / span if span > 0 else 0.0
    offsets = []
    if stream.encoding != "json":
        for i in np.unique(np.linspace(0, n - 1, min(n, OFFSET_SAMPLES)).astype(int)):
            stamp = _stamp_ns(stream.decode(stream.raw[i]))
            if stamp is None:
                break
            offsets.append(stamp - int(stream.log_time[i]))
    offset = float(np.median(offsets)) * 1e-9 if offsets else None
    return TopicInfo(stream.topic, stream.msgtype, n, rate, offset)


def _bag_summary(bag: BagData) -> list[str]:
    starts = [int(s.log_time.min()) for s in bag.topics.values() if len(s)]
    ends = [int(s.log_time.max()) for s in bag.topics.values() if len(s)]
    duration = (max(ends) - min(starts)) * 1e-9 if starts else 0.0
    lines = [
        f"format: {bag.format}; {len(bag.files)} file(s): {', '.join(Path(f).name for f in bag.files)}",
        f"duration: {duration:.3f} s (log time); messages: {sum(len(s) for s in bag.topics.values())}",
    ]
    if bag.broken:
        lines.append(f"read in part: {bag.broken}")
    lines += [f"{k}: {v}" for k, v in bag.metadata.items() if v not in ("", None)]
    rows = [topic_info(s) for s in bag.topics.values()]
    width = max([len(r.topic) for r in rows] + [5])
    twidth = max([len(r.msgtype) for r in rows] + [4])
    lines.append(f"{'topic':<{width}}  {'type':<{twidth}}  {'count':>7}  {'rate Hz':>8}  stamp - log time")
    for r in rows:
        offset = "no header" if r.offset_s is None else f"{r.offset_s:+.6f} s"
        lines.append(f"{r.topic:<{width}}  {r.msgtype:<{twidth}}  {r.count:>7}  {r.rate_hz:>8.1f}  {offset}")
    return lines


@dataclass(frozen=True)
class Inspection:
    """The report of one recording, and what ingest would keep of it."""

    lines: list[str]
    demos: list[segment.Demonstration]  # every demonstration cut
    kept: int  # how many of them data.demos keeps
    why_none: str | None  # why none is kept, naming the key to look at; None when some is


def _demo_lines(hlog: HapticLog, data: DictConfig) -> Inspection:
    lines = [
        f"pose from: {hlog.pose_source}; header stamps - log time: {hlog.clock_offset_s:+.6f} s",
        f"button events: {len(hlog.button_t)} on {data.topics.button or '(no button topic)'}"
        f" (field {data.button_field})",
    ]
    try:
        demos = segment.segment(hlog, min_samples=data.min_samples)
    except DataError as exc:
        why = str(exc)
        if not len(hlog.button_t):  # the cut fell back to motion onset: the button may be what is wrong
            on = f"on {data.topics.button}" if data.topics.button else "(data.topics.button=null)"
            why += (
                f"; no button events {on} (field {data.button_field}), so it was cut at motion onset: "
                "look at data.topics.button and data.button_field"
            )
        return Inspection(lines + [f"demonstrations: none cut: {exc}"], [], 0, why)
    how = "button" if len(hlog.button_t) else "motion onset"
    lines.append(f"demonstrations ({how}): {len(demos)}")
    lines.append("  index  kept  start (s)    end (s)  duration (s)  samples")
    for d in demos:
        kept = data.demos is None or d.index in set(data.demos)
        lines.append(
            f"  {d.index:>5}  {'yes' if kept else 'no':>4}  {d.t[0]:>9.3f}  {d.t[-1]:>9.3f}  "
            f"{d.t[-1] - d.t[0]:>12.3f}  {len(d.t):>7}"
        )
    clock = "header stamps" if str(data.stamp) == "header" else "log time"
    lines.append(f"  (sample times: {clock}, s since the first sample's, {hlog.time_origin_ns * 1e-9:.3f} s)")
    kept = sum(data.demos is None or d.index in set(data.demos) for d in demos)
    why = None
    if not kept:
        why = (
            f"{hlog.path}: {len(demos)} demonstration(s) cut (indices 0..{len(demos) - 1}), but "
            f"data.demos={list(data.demos)} keeps none of them"
        )
    return Inspection(lines, demos, kept, why)


def inspect_recording(recording: Recording, cfg: DictConfig, figure_dir: Path | None) -> Inspection:
    """The report of one recording (and its figure in ``figure_dir``)."""
    data = cfg.data
    bag = open_bag(recording.path, topics=None, msg_paths=tuple(data.msg_paths), on_truncated="salvage")
    lines = [f"== {recording.path}  (case {recording.case})", *_bag_summary(bag)]
    try:
        hlog = read_recording(recording, data)
    except DataError as exc:  # the message names the key (data.topics.pose, data.pose_field, ...)
        return Inspection(lines + [f"cannot read demonstrations with this config: {exc}"], [], 0, str(exc))
    found = _demo_lines(hlog, data)
    lines += found.lines
    if figure_dir is not None:
        lines.append(f"figure: {log_overview(hlog, found.demos, figure_dir / f'{recording.case}.png')}")
    return replace(found, lines=lines)


def main(argv: list[str] | None = None) -> int:
    parser = argument_parser("pipeline.tools.inspect_logs", __doc__)
    parser.add_argument(
        "items", nargs="+", help="recordings (files, rosbag2 directories, globs) and overrides"
    )
    parser.add_argument("--figures", default="inspect", help="directory for the figures (default: ./inspect)")
    parser.add_argument("--no-figures", action="store_true", help="print only")
    args = parser.parse_args(argv)
    overrides = [a for a in args.items if "=" in a]
    files = [a for a in args.items if "=" not in a]
    try:
        if not files:
            raise DataError("no recording named; expected files, rosbag2 directories or globs")
        cfg = compose_config(overrides)
        found = []
        for recording in expand(files):
            found.append(inspect_recording(recording, cfg, None if args.no_figures else Path(args.figures)))
            print("\n".join(found[-1].lines))
            print()
        # as ingest, whose run needs one demonstration to keep: none at all is a config that cannot run
        if not any(f.kept for f in found):
            sys.stdout.flush()  # the report before the verdict, where both go to one terminal
            why = "; ".join(f.why_none for f in found if f.why_none)
            raise DataError(f"no demonstration could be cut with this config: {why}")
    except DataError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
