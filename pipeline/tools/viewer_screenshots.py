"""``python -m pipeline.tools.viewer_screenshots RRD --out DIR``: one screenshot per tab of a recording's
blueprint.

Opens ``RRD`` in rerun's web viewer (served by the SDK, :func:`rerun.serve_web_viewer`) under headless
Chromium (Debian's ``chromium``, driven by Playwright; WebGL on the SwiftShader software rasteriser), and
for every tab of the default blueprint's root ``Tabs`` container writes ``DIR/<prefix>_<tab>.png``.

Any recording works (a run's ``recording.rrd``, a sweep's ``compare.rrd``): the tabs are read from the
blueprint stored in the file, and tab *i* is shown by loading, into the open viewer, a copy of that
blueprint (``.rbl``) whose root has tab *i* active, the top, blueprint and selection panels hidden and
the time panel collapsed; the time cursor stands at the end of the timeline the blueprint opens on (a
first pass plays at a million times real time), so every sample is drawn.  A tab counts as loaded when
the viewer has reported its data source finished and two successive screenshots are identical.

:func:`blank_reason` is the check the command and ``tests/pipeline/tools/test_viewer_screenshots.py`` apply:
a tab with
(almost) no coloured pixel and little ink below its tab bar is blank.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import re
import socket
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import quote

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from PIL import Image
from rerun.chunk import Chunk, RrdReader

from pipeline.runtime.cli import argument_parser

if TYPE_CHECKING:
    from playwright.sync_api import Page

#: Debian's package ``chromium``.
CHROMIUM = Path("/usr/bin/chromium")
#: Headless, as root, on a closed network (no background connections), WebGL without a GPU.
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--js-flags=--no-wasm-tier-up",  # the viewer's 50 MB of Wasm: baseline-compiled only, on 2 cores
)
SIZE = (1280, 800)
#: Rows of the screenshot outside the content area: the viewport's tab bar; the collapsed time panel.
CHROME_TOP, CHROME_BOTTOM = 60, 40
#: The viewer repaints, and takes in what it has received, on input only: a key that changes nothing.
NUDGE = "Shift"


class ViewerError(RuntimeError):
    """Chromium or its driver is missing, or the viewer failed to load."""


@dataclass(frozen=True)
class Tab:
    """A tab of the root container: its file-name part, its title and its blueprint path."""

    name: str
    title: str
    path: str


def _latest(chunk: Chunk, column: str) -> list | None:
    batch = chunk.to_record_batch()
    if column not in batch.schema.names:
        return None
    values = batch.column(column).to_pylist()
    return values[-1] if values else None


def read_blueprint(rrd: Path) -> tuple[str, list[Chunk], str, list[Tab]]:
    """The application id, the chunks of ``rrd``'s blueprint, its root container and the root's tabs
    (one pseudo-tab, the root itself, when the root is no ``Tabs`` container)."""
    reader = RrdReader(rrd)
    stores = reader.blueprints()
    if not stores:
        raise ViewerError(f"{rrd} holds no blueprint")
    chunks = reader.stream(store=stores[0]).to_chunks()
    by_path = {c.entity_path.lstrip("/"): c for c in chunks}  # one chunk per entity in a saved blueprint
    root_id = _latest(by_path["viewport"], "ViewportBlueprint:root_container")
    root = f"container/{bytes(root_id[0]).hex()}"
    root = next(p for p in by_path if p.replace("-", "") == root)

    def title(path: str) -> str:
        kind = "ContainerBlueprint" if path.startswith("container/") else "ViewBlueprint"
        name = _latest(by_path[path], f"{kind}:display_name")
        return name[0] if name else path.split("/")[0]

    kind = _latest(by_path[root], "ContainerBlueprint:container_kind")
    contents = _latest(by_path[root], "ContainerBlueprint:contents") if kind == [1] else None
    paths = contents or [root]
    tabs, seen = [], set()
    for i, path in enumerate(paths):
        t = title(path)
        name = re.sub(r"[^a-z0-9]+", "_", t.split(":")[0].lower()).strip("_") or f"tab{i}"
        name = f"{name}_{i}" if name in seen else name
        seen.add(name)
        tabs.append(Tab(name, t, path))
    return stores[0].application_id, chunks, root, tabs


class _TabBlueprint(rrb.Blueprint):
    """The stored blueprint's chunks, then (one step later on its timeline) tab ``tab`` of ``root``
    active, the panels out of the way, and a playback ``speed`` (``None``: the viewer's default)."""

    def __init__(self, chunks: list[Chunk], root: str, tab: Tab, speed: float | None = None) -> None:
        super().__init__()
        self.chunks, self.root, self.tab, self.speed = chunks, root, tab, speed

    def _log_to_stream(self, stream: rr.RecordingStream) -> None:
        rr.send_chunks(self.chunks, recording=stream)
        stream.set_time("blueprint", sequence=1)
        if self.tab.path != self.root:
            stream.log(self.root, rrb.archetypes.ContainerBlueprint.from_fields(active_tab=self.tab.path))
        rrb.TopPanel(state="hidden")._log_to_stream(stream)
        rrb.BlueprintPanel(state="hidden")._log_to_stream(stream)
        rrb.SelectionPanel(state="hidden")._log_to_stream(stream)
        rrb.TimePanel(state="collapsed", playback_speed=self.speed, loop_mode="off")._log_to_stream(stream)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Files(http.server.BaseHTTPRequestHandler):
    """Serves the files of ``files`` (name -> path), readable from the viewer's origin."""

    def __init__(self, *args, files: dict[str, Path], **kwargs) -> None:
        self.files = files
        super().__init__(*args, **kwargs)

    def do_GET(self) -> None:  # noqa: N802 (the handler's protocol)
        path = self.files.get(self.path.lstrip("/"))
        if path is None:
            self.send_error(404)
            return
        self.send_response(200)
        self.send_header("Access-Control-Allow-Origin", "*")
        self.send_header("Content-Type", "application/octet-stream")
        self.send_header("Content-Length", str(path.stat().st_size))
        self.end_headers()
        with open(path, "rb") as f:
            while block := f.read(1 << 20):
                self.wfile.write(block)

    def log_message(self, *args) -> None:
        pass


@contextmanager
def _serve(files: dict[str, Path]) -> Iterator[str]:
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", _free_port()), functools.partial(_Files, files=files)
    )
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def missing() -> str | None:
    """Why screenshots cannot be taken here (no Chromium, no Playwright), or None."""
    if not CHROMIUM.exists():
        return f"{CHROMIUM} is absent (Debian: apt-get install chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the Python package playwright is absent (pip install playwright; no `playwright install`)"
    return None


def _settle(page: Page, finished: list[str], url: str, timeout: float, still: bool = True) -> bytes | None:
    """Until the viewer has reported ``url`` loaded and (``still``) two screenshots a beat apart are
    identical, or ``timeout`` seconds; the last screenshot (PNG)."""
    end, shot = time.monotonic() + timeout, None
    while not any(url in m for m in finished) and time.monotonic() < end:
        page.keyboard.press(NUDGE)
        page.wait_for_timeout(200)
    previous = None
    while still and time.monotonic() < end:
        page.keyboard.press(NUDGE)
        page.wait_for_timeout(300)
        if (shot := page.screenshot()) == previous:
            return shot
        previous = shot
    if time.monotonic() >= end:
        print(f"  (not settled after {timeout:.0f} s: taken as is)", file=sys.stderr)
    return shot


def screenshot_tabs(
    rrd: Path, out: Path, prefix: str | None = None, timeout: float = 60.0, size: tuple[int, int] = SIZE
) -> list[Path]:
    """One PNG per tab of ``rrd``'s blueprint, ``out/<prefix>_<tab>.png`` (``prefix``: the file's
    stem), in tab order, at the end of the timeline the blueprint opens on; ``size``: the page's, in
    pixels."""
    if reason := missing():
        raise ViewerError(reason)
    from playwright.sync_api import sync_playwright

    rrd, prefix = Path(rrd).resolve(), prefix or Path(rrd).stem
    app_id, chunks, root, tabs = read_blueprint(rrd)
    out.mkdir(parents=True, exist_ok=True)
    web_port = _free_port()
    rr.serve_web_viewer(web_port=web_port, open_browser=False)
    written = []
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as pw:
        # First tab 0 played at a million times real time: the time cursor runs to the end and stops.
        blueprints = [("end.rbl", _TabBlueprint(chunks, root, tabs[0], speed=1e6))]
        blueprints += [(f"tab{i}.rbl", _TabBlueprint(chunks, root, t, speed=1.0)) for i, t in enumerate(tabs)]
        files = {"recording.rrd": rrd}
        for name, blueprint in blueprints:
            blueprint.save(app_id, Path(tmp) / name)
            files[name] = Path(tmp) / name
        with _serve(files) as base:
            browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=list(FLAGS))
            page = browser.new_page(viewport={"width": size[0], "height": size[1]})
            finished: list[str] = []  # the viewer's console line "Data source <url> has finished"
            page.on("console", lambda m: finished.append(m.text) if "has finished" in m.text else None)
            t0 = time.monotonic()
            query = "renderer=webgl&theme=light&persist=0&hide_welcome_screen"
            page.goto(f"http://127.0.0.1:{web_port}/?url={quote(f'{base}/recording.rrd', safe='')}&{query}")
            page.wait_for_function("window._handle !== undefined", timeout=timeout * 1000)
            page.focus("canvas")  # where the key presses that make it repaint (NUDGE) go
            _settle(page, finished, f"{base}/recording.rrd", timeout, still=False)
            if not any(f"{base}/recording.rrd" in m for m in finished):
                raise ViewerError(f"the viewer had not loaded {rrd} after {timeout:.0f} s")
            page.evaluate("url => window._handle.add_receiver(url)", f"{base}/end.rbl")
            _settle(page, finished, f"{base}/end.rbl", timeout)
            if page.evaluate("window._handle.has_panicked()"):
                raise ViewerError(f"the viewer crashed: {page.evaluate('window._handle.panic_message()')}")
            print(f"{rrd}: loaded in {time.monotonic() - t0:.1f} s; {len(tabs)} tabs")
            for (name, _), tab in zip(blueprints[1:], tabs):
                t0 = time.monotonic()
                page.evaluate("url => window._handle.add_receiver(url)", f"{base}/{name}")
                shot = _settle(page, finished, f"{base}/{name}", timeout) or page.screenshot()
                path = out / f"{prefix}_{tab.name}.png"
                path.write_bytes(shot)
                print(f"  {path}  ({tab.title}; {time.monotonic() - t0:.1f} s)", flush=True)
                written.append(path)
            browser.close()
    return written


def content(png: Path) -> np.ndarray:
    """The content area of a screenshot (below the viewport's tab bar, above the time panel), RGB."""
    rgb = np.asarray(Image.open(png).convert("RGB"))
    return rgb[CHROME_TOP : rgb.shape[0] - CHROME_BOTTOM]


def blank_reason(png: Path, min_colourful: float = 0.001, min_ink: float = 0.02) -> str | None:
    """Why a screenshot's content area is blank, or None.

    Not blank: at least ``min_colourful`` of its pixels are coloured (channels apart by over 60: data,
    which is drawn in colour, where the viewer's own axes, grids and labels are grey), or, for text,
    at least ``min_ink`` of them differ (by over 24 in a channel) from its most common colour.  The
    views of a recording without data reach neither (at most 0.8 % ink:
    ``tests/pipeline/tools/test_viewer_screenshots.py``);
    a sweep's summary of two small tables, 2.96 %.
    """
    area = content(png).reshape(-1, 3).astype(int)
    colourful = float(np.mean(area.max(axis=1) - area.min(axis=1) > 60))
    codes, counts = np.unique(area @ np.array([1 << 16, 1 << 8, 1]), return_counts=True)
    background = (codes[np.argmax(counts)] >> np.array([16, 8, 0])) & 255
    ink = float(np.mean(np.abs(area - background).max(axis=1) > 24))
    if colourful >= min_colourful or ink >= min_ink:
        return None
    limits = f"{min_colourful:.1%}, {min_ink:.0%}"
    return f"{png.name}: {colourful:.2%} coloured, {ink:.2%} inked pixels (under {limits})"


def _page_size(text: str) -> tuple[int, int]:
    """``"1280x800"`` -> ``(1280, 800)``; argparse turns the error into a usage message."""
    match = re.fullmatch(r"(\d+)x(\d+)", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, e.g. 1280x800, got {text!r}")
    return int(match[1]), int(match[2])


def main(argv: list[str] | None = None) -> int:
    """The command line: ``RRD --out DIR [--prefix P] [--timeout S] [--size WxH]``; exit status 1 when a
    tab is blank, 2 without Chromium or Playwright."""
    parser = argument_parser("pipeline.tools.viewer_screenshots", __doc__)
    parser.add_argument("rrd", type=Path, help="a rerun recording (.rrd) with a default blueprint")
    parser.add_argument("--out", type=Path, required=True, help="directory of the PNGs")
    parser.add_argument("--prefix", help="file-name prefix (default: the recording's stem)")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for each tab")
    parser.add_argument(
        "--size",
        type=_page_size,
        default=SIZE,
        help=f"page size, WIDTHxHEIGHT pixels (default {SIZE[0]}x{SIZE[1]})",
    )
    args = parser.parse_args(argv)
    try:
        paths = screenshot_tabs(args.rrd, args.out, args.prefix, args.timeout, args.size)
    except ViewerError as e:
        print(f"viewer_screenshots: {e}", file=sys.stderr)
        return 2
    blank = [r for p in paths if (r := blank_reason(p))]
    for reason in blank:
        print(f"blank: {reason}", file=sys.stderr)
    return 1 if blank else 0


if __name__ == "__main__":
    sys.exit(main())
