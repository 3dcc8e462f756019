"""Reading a recording back with rerun's own reader, for the structural tests of the recordings."""

from __future__ import annotations

from pathlib import Path

import rerun.chunk as rrc


def chunks(path: Path) -> dict[str, list[tuple[bool, tuple[str, ...], dict]]]:
    """entity -> [(static, timelines, columns as lists)] of the recording."""
    out: dict[str, list] = {}
    for chunk in rrc.RrdReader(path).stream().collect().stream():
        batch = chunk.to_record_batch().to_pydict()
        out.setdefault(chunk.entity_path, []).append((chunk.is_static, tuple(chunk.timeline_names), batch))
    return out


def blueprint(path: Path) -> dict[str, dict]:
    """blueprint entity -> its components (last value of each), from the saved default blueprint."""
    reader = rrc.RrdReader(path)
    (store,) = reader.blueprints()
    out: dict[str, dict] = {}
    for chunk in reader.stream(store=store).collect().stream():
        for k, v in chunk.to_record_batch().to_pydict().items():
            if ":" in k:  # the last row; a one-instance component as its value
                last = v[-1]
                out.setdefault(chunk.entity_path, {})[k] = last[0] if len(last) == 1 else last
    return out


def views(bp: dict[str, dict]) -> list[tuple[str, str, str]]:
    """(class, name, origin) of every view of a blueprint read by :func:`blueprint`."""
    keys = ("ViewBlueprint:class_identifier", "ViewBlueprint:display_name", "ViewBlueprint:space_origin")
    return [tuple(c.get(k, "") for k in keys) for c in bp.values() if keys[0] in c]  # type: ignore[misc]
