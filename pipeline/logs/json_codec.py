"""The JSON encoding of a log: the haptic sample schema, its decoder factory, sample encode/decode.

A JSON MCAP has message encoding ``json`` and schema encoding ``jsonschema``; every message is one
haptic sample on the pose topic, following :data:`HAPTIC_SAMPLE_SCHEMA` (see
:func:`haptic_sample_schema_doc`).  It exists for devices without ROS: any language can write it.
There is no separate button topic: the button state rides on every sample, and
:func:`button_events` / :func:`button_states` convert between that and the events of a
:class:`~pipeline.logs.haptic_log.HapticLog`.

Decoding is strict (unknown fields, a malformed stamp or vector, a field present in some samples
only all raise :class:`DataError` naming the field and the stamp), because a lenient reader would
turn a faulty exporter into silently wrong demonstrations.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.records import Schema

from pipeline.logs.haptic_log import stamp_dict
from pipeline.logs.stream import TopicStream
from pipeline.runtime.errors import DataError

__all__ = [
    "HAPTIC_SAMPLE_SCHEMA",
    "HAPTIC_SAMPLE_SCHEMA_NAME",
    "SCHEMA_ENCODING",
    "JsonDecoderFactory",
    "JsonSamples",
    "button_events",
    "button_states",
    "decode_samples",
    "encode_samples",
    "haptic_sample_schema_doc",
]

HAPTIC_SAMPLE_SCHEMA_NAME = "idmp/HapticSample"
SCHEMA_ENCODING = "jsonschema"

#: JSON Schema (draft 2020-12) of one haptic sample, the message of a JSON-encoded log.
HAPTIC_SAMPLE_SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "$id": "https://github.com/idmp/schemas/HapticSample.json",
    "title": HAPTIC_SAMPLE_SCHEMA_NAME,
    "description": "One sample of a haptic device (pen-tip pose in the device base frame). "
    "Units: metres, metres per second, newtons.",
    "type": "object",
    "required": ["stamp", "position"],
    "additionalProperties": False,
    "properties": {
        "stamp": {
            "description": "Sample time, as builtin_interfaces/Time.",
            "type": "object",
            "required": ["sec", "nanosec"],
            "properties": {
                "sec": {"type": "integer"},
                "nanosec": {"type": "integer", "minimum": 0, "maximum": 999999999},
            },
        },
        "frame_id": {"type": "string"},
        "position": {
            "description": "Pen-tip position [x, y, z], metres.",
            "type": "array",
            "items": {"type": "number"},
            "minItems": 3,
            "maxItems": 3,
        },
        "velocity": {
            "description": "Optional device-estimated velocity, m/s (informational; align derives its own).",
            "type": "array",
            "items": {"type": "number"},
            "minItems": 3,
            "maxItems": 3,
        },
        "force": {
            "description": "Optional force [fx, fy, fz], newtons.",
            "type": "array",
            "items": {"type": "number"},
            "minItems": 3,
            "maxItems": 3,
        },
        "buttons": {
            "description": "Optional button states by name; read_log's button_field picks one.",
            "type": "object",
            "additionalProperties": {"type": "boolean"},
        },
    },
}


def haptic_sample_schema_doc() -> str:
    """The JSON schema of a haptic sample, pretty-printed (the README quotes this).

    Example message::

        {"stamp": {"sec": 1700000000, "nanosec": 2500000}, "frame_id": "phantom_base",
         "position": [-0.0437, -0.0031, 0.0], "force": [0.0, 0.0, 0.4], "buttons": {"grey": true}}

    A log's JSON messages all go on the pose topic; button events are the changes of
    ``buttons[button_field]`` between consecutive samples.  Python's ``json`` writes and reads
    ``NaN``/``Infinity`` tokens, which a faulty device may produce; ``align`` then refuses them.
    """
    return json.dumps(HAPTIC_SAMPLE_SCHEMA, indent=2)


class JsonDecoderFactory(McapDecoderFactory):
    """mcap has no JSON decoder: decode ``json`` messages with ``json.loads`` (any schema)."""

    def decoder_for(self, message_encoding: str, schema: Schema | None) -> Callable[[bytes], Any] | None:
        if message_encoding != "json":
            return None
        return json.loads


# --------------------------------------------------------------------------------------------
# Decoding
# --------------------------------------------------------------------------------------------


@dataclass
class JsonSamples:
    """The pose topic of a JSON log as arrays: stamps (ns), positions, force or ``None``, buttons."""

    stamps: np.ndarray
    position: np.ndarray
    force: np.ndarray | None
    buttons: list[dict]


def _vec3(path: str, topic: str, obj: dict, key: str, stamp: int) -> list[float]:
    v = obj.get(key)
    if (
        not isinstance(v, list)
        or len(v) != 3
        or not all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in v)
    ):
        raise DataError(
            f"{path}: topic {topic}: field {key!r} at stamp {stamp * 1e-9:.9f} s is {v!r}; expected 3 numbers"
        )
    return v


def _sample(path: str, topic: str, raw: bytes, log_time: int) -> tuple[dict, int]:
    """One message as ``(object, stamp_ns)``, its JSON, stamp and field names checked."""
    try:
        obj = json.loads(raw)
    except ValueError as exc:
        raise DataError(
            f"{path}: topic {topic}: message at log_time {log_time * 1e-9:.6f} s is not JSON: {exc}"
        ) from None
    st = obj.get("stamp") if isinstance(obj, dict) else None
    if not (isinstance(st, dict) and isinstance(st.get("sec"), int) and isinstance(st.get("nanosec"), int)):
        raise DataError(
            f"{path}: topic {topic}: field 'stamp' at log_time {log_time * 1e-9:.6f} s is {st!r}; "
            "expected {'sec': int, 'nanosec': int}"
        )
    stamp = st["sec"] * 1_000_000_000 + st["nanosec"]
    allowed = set(HAPTIC_SAMPLE_SCHEMA["properties"])
    extra = set(obj) - allowed
    if extra:
        raise DataError(
            f"{path}: topic {topic}: unknown field(s) {sorted(extra)} at stamp {stamp * 1e-9:.9f} s; "
            f"expected only {sorted(allowed)}"
        )
    return obj, stamp


def decode_samples(path: str, stream: TopicStream) -> JsonSamples:
    """Decode a JSON pose topic (schema :data:`HAPTIC_SAMPLE_SCHEMA_NAME`), sample by sample.

    Raises
    ------
    DataError
        A message that is not JSON; a bad or unknown field; ``force`` in some samples only (the
        log's force must cover every sample or none).
    """
    topic = stream.topic
    n = len(stream)
    stamps = np.empty(n, np.int64)
    pos = np.empty((n, 3))
    force = np.empty((n, 3))
    has_force = np.zeros(n, bool)
    buttons: list[dict] = []
    for i, (raw, log_time) in enumerate(zip(stream.raw, stream.log_time)):
        obj, stamp = _sample(path, topic, raw, int(log_time))
        stamps[i] = stamp
        pos[i] = _vec3(path, topic, obj, "position", stamp)
        if "force" in obj:
            force[i] = _vec3(path, topic, obj, "force", stamp)
            has_force[i] = True
        b = obj.get("buttons", {})
        if not isinstance(b, dict):
            raise DataError(
                f"{path}: topic {topic}: field 'buttons' at stamp {stamp * 1e-9:.9f} s is {b!r}; "
                "expected an object of booleans"
            )
        buttons.append(b)
    if has_force.any() and not has_force.all():
        i = int(np.flatnonzero(~has_force)[0])
        raise DataError(
            f"{path}: topic {topic}: field 'force' missing at stamp {stamps[i] * 1e-9:.9f} s "
            "but present in other samples"
        )
    return JsonSamples(stamps, pos, force if has_force.any() else None, buttons)


def button_events(buttons: list[dict], button_field: str, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(button_t, button_pressed)``: the changes of ``buttons[button_field]`` between samples.

    A sample without the key counts as released; the state before the first sample is released.
    """
    state = np.array([bool(b.get(button_field, False)) for b in buttons])
    changed = np.flatnonzero(np.diff(np.concatenate([[False], state])) != 0)
    return t[changed], state[changed]


# --------------------------------------------------------------------------------------------
# Encoding
# --------------------------------------------------------------------------------------------


def button_states(stamps: np.ndarray, event_stamps: np.ndarray, pressed: np.ndarray) -> np.ndarray:
    """The button state at each sample stamp: that of the last event at or before it (else released)."""
    state = np.zeros(len(stamps), bool)
    if len(event_stamps):
        k = np.searchsorted(event_stamps, stamps, side="right") - 1
        state = np.where(k >= 0, pressed[np.maximum(k, 0)], False)
    return state


def encode_samples(
    stamps: np.ndarray,
    position: np.ndarray,
    force: np.ndarray | None,
    state: np.ndarray,
    *,
    frame_id: str,
    button_field: str | None,
) -> list[bytes]:
    """One compact JSON message per sample.

    ``force`` is written when given; the ``buttons`` object (``{button_field: state}``) only when
    ``button_field`` is given, i.e. the log has a button topic.
    """
    out = []
    for i, s in enumerate(stamps):
        obj: dict[str, Any] = {"stamp": stamp_dict(s), "frame_id": frame_id, "position": position[i].tolist()}
        if force is not None:
            obj["force"] = np.asarray(force[i], float).tolist()
        if button_field is not None:
            obj["buttons"] = {button_field: bool(state[i])}
        out.append(json.dumps(obj, separators=(",", ":")).encode())
    return out
