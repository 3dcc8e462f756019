"""Read a haptic demonstration recording, in any form a lab has, into a :class:`HapticLog`.

:func:`read_log` assembles; each step is a module of its own:

1. :func:`pipeline.logs.bags.open_bag` opens the recording (an ``.mcap`` file, a rosbag2 directory
   of either storage, a ``.db3`` or a ROS 1 ``.bag``) into per-topic streams of serialised messages
   in file order, with the definitions to decode them (:mod:`pipeline.logs.typestore`);
2. :mod:`pipeline.logs.shapes` reads the pose from whatever message carries it (PoseStamped,
   PoseWithCovarianceStamped, TransformStamped, TFMessage, PointStamped, Vector3Stamped, or any message
   with ``pose_field``), the button from any boolean or integer field (``buttons[0]`` included), the
   wrench and the joints; a JSON MCAP's samples are read by :mod:`pipeline.logs.json_codec`;
3. a joints-only log gets its pose from the forward kinematics of a device model
   (:mod:`pipeline.robots.haptic_devices`);
4. everything is put on the two clocks described in :mod:`pipeline.logs.haptic_log`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.logs import shapes
from pipeline.logs.bags import open_bag
from pipeline.logs.haptic_log import JOINT_STATE, HapticLog, Topics
from pipeline.logs.json_codec import HAPTIC_SAMPLE_SCHEMA_NAME, button_events, decode_samples
from pipeline.logs.modes import OnTruncated, StampSource, as_mode
from pipeline.logs.stream import BagData, TopicStream
from pipeline.robots.haptic_devices import DEVICES, device
from pipeline.runtime.errors import DataError

__all__ = ["read_log"]

_ROLES = ("pose", "button", "wrench", "joints")
#: The joints of a device model that place the pen; the rest (the gimbal) orient it.
ARM_JOINTS = 3
#: Farther than any desktop haptic device reaches (the Touch: ~0.2 m), nearer than millimetres read as m.
MAX_REACH_M = 2.0


@dataclass
class _Pose:
    """The samples the positions come from, before they are put on the clocks."""

    log_time: np.ndarray
    stamp: np.ndarray | None
    position: np.ndarray
    orientation: np.ndarray | None
    source: str
    force: np.ndarray | None = None  # a JSON sample carries its force ...
    buttons: list[dict] | None = None  # ... and its button state


def read_log(
    path: str | Path,
    topics: Topics = Topics(),
    *,
    button_field: str = "data",
    on_truncated: OnTruncated | str = OnTruncated.salvage,
    required: tuple[str, ...] = ("pose",),
    pose_decoder: str = "fast",
    stamp: StampSource | str = StampSource.header,
    pose_field: str | None = None,
    frame: str | None = None,
    kinematics: str | None = None,
    msg_paths: tuple[str, ...] | list[str] = (),
    position_scale: float = 1.0,
) -> HapticLog:
    """Read a demonstration recording.

    Parameters
    ----------
    path : str or Path
        An ``.mcap``, ``.db3`` or ``.bag`` file, or a rosbag2 directory.
    topics : Topics
        Topic names (``conf/data/*.yaml``).
    button_field : str
        The button message's field that is non-zero while the user records: ``data`` (std_msgs/Bool),
        ``grey_button`` (omni_msgs/OmniButtonEvent), ``buttons[0]`` (an element of an array); for JSON
        logs the key of the sample's ``buttons``.
    on_truncated : OnTruncated or its value, {"salvage", "refuse"}
        A truncated or unfinished file: keep the messages before the break (the demonstration the
        break interrupts is dropped later, by name) and warn, or raise :class:`DataError`.
    required : tuple of str
        :class:`Topics` fields that must be present (``"pose"`` always is, unless ``kinematics``;
        ``"button"`` is whenever ``topics.button`` names another topic than :class:`Topics`' default).
    pose_decoder : {"fast", "generic"}
        ``fast`` takes the vectorised PoseStamped path where the layout allows; ``generic`` decodes
        every message.
    stamp : StampSource or its value, {"header", "log"}
        Sample times from the messages' header stamps (log time for a message without one) or from
        the recorder's log time.
    pose_field, frame : str, optional
        A dotted path to the Pose/Point/Vector3/Transform inside the pose message; the stylus frame of
        a TFMessage (see :func:`pipeline.logs.shapes.pose_samples`).
    kinematics : str, optional
        A device model of :data:`pipeline.robots.haptic_devices.DEVICES`: the pose is its forward kinematics
        of the joints topic (drivers that publish no pose).
    msg_paths : sequence of str
        Directories or ``.msg`` files defining message types the recording does not carry.
    position_scale : float
        Metres per unit of the pose topic's positions (0.001 for a driver publishing millimetres).

    Raises
    ------
    ValueError
        ``on_truncated``, ``stamp`` or ``pose_decoder`` is none of its values.
    DataError
        Everything a recording can be wrong in (see :func:`pipeline.logs.bags.open_bag` and
        :mod:`pipeline.logs.shapes`), a required topic missing (the message lists the topics present;
        for a pose, also the ``data.kinematics`` route where the recording has joint states), a JSON log
        without the button field.
    """
    if pose_decoder not in ("fast", "generic"):
        raise ValueError(f"pose_decoder must be 'fast' or 'generic', got {pose_decoder!r}")
    on_truncated = as_mode(OnTruncated, on_truncated, "on_truncated")
    stamp = as_mode(StampSource, stamp, "stamp")
    path = str(path)
    names = {role: getattr(topics, role) for role in _ROLES}
    needed = {"joints"} if kinematics else {"pose"}
    wanted = [t for t in names.values() if t]
    # stacklevel=2: a salvage warning names the code that asked for the file, not this module
    bag = open_bag(path, topics=wanted, msg_paths=tuple(msg_paths), on_truncated=on_truncated, stacklevel=2)
    if kinematics:  # the pose is computed, so its topic may be absent (a joints-only driver)
        required = tuple(r for r in required if r != "pose")
    if _button_required(topics):
        needed.add("button")
    # in _ROLES' order, the pose first: a wrong button is news only once the positions can be read
    # (a name that is no role sorts last, and _require refuses it)
    for role in sorted(needed | set(required), key=lambda r: _ROLES.index(r) if r in _ROLES else len(_ROLES)):
        _require(bag, role, names)
    if kinematics:
        pose = _forward_kinematics(path, bag.topics[names["joints"]], kinematics, pose_decoder == "fast")
    else:
        pose = _pose(path, bag.topics[names["pose"]], pose_decoder, pose_field, frame)
        if position_scale != 1.0:
            pose.position = pose.position * position_scale

    sample_ns = pose.stamp if stamp is StampSource.header and pose.stamp is not None else pose.log_time
    origin, log_origin = int(sample_ns.min()), int(pose.log_time.min())
    log_t = (pose.log_time - log_origin) * 1e-9
    offset = 0.0 if pose.stamp is None else float(np.median(pose.stamp - pose.log_time)) * 1e-9

    if pose.buttons is not None:  # JSON: the button events are changes of a field of the samples
        _check_json_button(path, names["pose"], pose.buttons, button_field)
        button_t, button_pressed = button_events(pose.buttons, button_field, log_t)
    else:
        button_t, button_pressed = _button_events(path, bag, names["button"], button_field, log_origin)
    fast = pose_decoder == "fast"
    force = pose.force if pose.force is not None else _force(path, bag, names["wrench"], pose.log_time, fast)
    joints, joint_names = _joints(path, bag, names["joints"], pose.log_time, fast)
    _check_units(path, pose)
    same_clock = np.array_equal(sample_ns, pose.log_time)
    return HapticLog(
        path=path,
        t=(sample_ns - origin) * 1e-9,
        position=pose.position,
        force=force,
        joints=joints,
        joint_names=joint_names,
        button_t=button_t,
        button_pressed=button_pressed,
        topics_found=bag.types(),
        time_origin_ns=origin,
        orientation=pose.orientation,
        log_t=None if same_clock else log_t,
        log_origin_ns=None if same_clock else log_origin,
        clock_offset_s=offset,
        broken=bag.broken,
        pose_source=pose.source,
    )


def _button_required(topics: Topics) -> bool:
    """Whether ``topics.button`` must be in the recording: it names a topic other than the default.

    The default (the Touch driver's ``/phantom/button``) stands in every configuration, so a bag without
    a button (the JSON example, WPI's geomagic_control bag) must still be cut at motion onset under it.
    Any other name was chosen (by the user or a preset); a recording without it is refused rather than
    silently cut at motion onset.  ``None`` asks for no button.
    """
    return topics.button is not None and topics.button != Topics.button


def _require(bag: BagData, role: str, names: dict[str, str | None]) -> None:
    """Refuse a recording that lacks the topic of ``role``, listing the topics it has."""
    if role not in names:
        raise ValueError(f"required names a Topics field; got {role!r}, expected one of {list(names)}")
    topic = names[role]
    stream = bag.topics.get(topic) if topic else None
    if stream is None or len(stream) == 0:
        have = ", ".join(f"{k} [{v}]" for k, v in bag.types().items()) or "none"
        key = f"data.topics.{role}"
        inspect = f"(python -m pipeline.tools.inspect_logs {bag.path} lists them)"
        if role == "button":  # without a button, the cut is by motion onset: say how to ask for that
            todo = f"Set {key} to the button's topic, or {key}=null to cut at motion onset {inspect}"
        else:
            todo = f"Set {key} {inspect}" + (_kinematics_route(bag) if role == "pose" else "")
        raise DataError(
            f"{bag.path}: {role} topic {topic!r} not found (or has no messages); topics in the file: {have}. "
            f"{todo}"
        )


def _kinematics_route(bag: BagData) -> str:
    """The other way to a pose, when the recording has joint states: a device model's forward kinematics
    (a joints-only driver, e.g. WPI's geomagic_control); ``""`` without a JointState topic."""
    joints = [
        name
        for name, s in bag.topics.items()
        if s.msgtype == JOINT_STATE and bag.counts.get(name, len(s)) > 0
    ]
    if not joints:
        return ""
    topic = joints[0] if len(joints) == 1 else f"<one of {', '.join(joints)}>"
    return (
        f"; or compute the pose from the joint states: data.kinematics=<device> data.topics.joints={topic}, "
        f"<device> one of {', '.join(sorted(DEVICES))}"
    )


def _pose(path: str, stream: TopicStream, decoder: str, pose_field: str | None, frame: str | None) -> _Pose:
    if stream.encoding == "json":
        if stream.msgtype != HAPTIC_SAMPLE_SCHEMA_NAME:
            raise DataError(
                f"{path}: topic {stream.topic}: unknown schema {stream.msgtype!r} for json messages; "
                f"expected {HAPTIC_SAMPLE_SCHEMA_NAME!r} (jsonschema)"
            )
        s = decode_samples(path, stream)
        return _Pose(stream.log_time, s.stamps, s.position, None, _source(stream), s.force, s.buttons)
    p = shapes.pose_samples(stream, path=path, pose_field=pose_field, frame=frame, fast=decoder == "fast")
    source = _source(stream, pose_field)
    if p.frame is not None:
        source += f", frame {p.frame} ({p.skipped} message(s) without it skipped)"
    return _Pose(p.log_time, p.stamp, p.position, p.orientation, source)


def _source(stream: TopicStream, field: str | None = None) -> str:
    return f"{stream.msgtype} on {stream.topic}" + (f", field {field}" if field else "")


def _check_units(path: str, pose: _Pose) -> None:
    """Refuse positions no haptic device reaches: a driver publishing millimetres (WPI's ``pose``,
    ``omni_msgs/OmniState``) read as metres would otherwise give a skill a thousand times too big."""
    # non-finite samples are align's to refuse or drop, with their time: they say nothing of the units
    finite = pose.position[np.all(np.isfinite(pose.position), axis=1)]
    reach = float(np.max(np.abs(finite))) if len(finite) else 0.0
    if reach > MAX_REACH_M:
        raise DataError(
            f"{path}: the positions ({pose.source}) reach {reach:.1f} m from the origin; a haptic device's "
            f"workspace is within {MAX_REACH_M} m. Does the driver publish millimetres? Then set "
            "data.position_scale=0.001, or take the joints through data.kinematics"
        )


def _forward_kinematics(path: str, stream: TopicStream, model: str, fast: bool) -> _Pose:
    """The pose of a joints-only log: the device model's forward kinematics of each joint sample."""
    dev = device(model)
    js = shapes.joint_samples(stream, path=path, fast=fast)
    q = _driver_order(path, stream.topic, js.names, js.position, dev.joint_names)
    position, orientation = dev.forward(q)
    source = f"forward kinematics ({dev.name}) of {stream.topic}"
    return _Pose(js.log_time, js.stamp, position, orientation, source)


def _driver_order(
    path: str, topic: str, names: tuple[str, ...], q: np.ndarray, expected: tuple[str, ...]
) -> np.ndarray:
    """The joint columns in the device model's order, by name: all of them when the message has the
    gimbal's too (position and orientation), else the arm's three (position only)."""
    arm = expected[:ARM_JOINTS]
    missing = [n for n in arm if n not in names]
    if missing:
        raise DataError(
            f"{path}: topic {topic}: joints {missing} of the device model are not in the message "
            f"(it names {list(names)}); expected {list(expected)} (at least the first {ARM_JOINTS})"
        )
    use = expected if all(n in names for n in expected) else arm
    return q[:, [names.index(n) for n in use]]


def _check_json_button(path: str, topic: str | None, buttons: list[dict], field: str) -> None:
    """A JSON log whose samples carry buttons, but not ``field``, is a wrong field, not 'no button'."""
    keys = sorted({k for b in buttons for k in b})
    if keys and field not in keys:
        raise DataError(
            f"{path}: topic {topic}: the samples' buttons have no key {field!r}; they have {keys}. "
            f"Set data.button_field to one of them"
        )


def _button_events(
    path: str, bag: BagData, topic: str | None, field: str, log_origin: int
) -> tuple[np.ndarray, np.ndarray]:
    """``(button_t, button_pressed)`` on the log clock, in log-time order; empty without a topic."""
    if not topic or (stream := bag.topics.get(topic)) is None or len(stream) == 0:
        return np.zeros(0), np.zeros(0, bool)
    b = shapes.button_samples(stream, field, path=path)
    order = np.argsort(b.log_time, kind="stable")
    return (b.log_time[order] - log_origin) * 1e-9, np.asarray(b.pressed, bool)[order]


def _force(path: str, bag: BagData, topic: str | None, log_time: np.ndarray, fast: bool) -> np.ndarray | None:
    if not topic or (stream := bag.topics.get(topic)) is None or len(stream) == 0:
        return None
    w = shapes.wrench_samples(stream, path=path, fast=fast)
    return _resample(w.log_time, w.force, log_time)


def _joints(
    path: str, bag: BagData, topic: str | None, log_time: np.ndarray, fast: bool
) -> tuple[np.ndarray | None, tuple[str, ...]]:
    if not topic or (stream := bag.topics.get(topic)) is None or len(stream) == 0:
        return None, ()
    js = shapes.joint_samples(stream, path=path, fast=fast)
    return _resample(js.log_time, js.position, log_time), js.names


def _resample(src_ns: np.ndarray, v: np.ndarray, at_ns: np.ndarray) -> np.ndarray:
    """Each column of ``v`` (at log times ``src_ns``) interpolated onto ``at_ns``, held at the ends."""
    order = np.argsort(src_ns, kind="stable")
    base = int(min(src_ns.min(), at_ns.min()))  # float seconds from a near origin keep ns resolution
    ts, at = (src_ns[order] - base) * 1e-9, (at_ns - base) * 1e-9
    vs: Any = v[order]
    return np.column_stack([np.interp(at, ts, vs[:, j]) for j in range(vs.shape[1])])
