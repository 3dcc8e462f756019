"""Artifacts of ``simulate``: every planned skill executed on the simulated arm by every controller.

``<case>__<controller>.npz``
    the arrays of one run (:data:`RUN_ARRAYS`, every 1 kHz step) and its :data:`FLAGS`; and the
    recording's copy of :data:`VIEW_ARRAYS`, every ``every``-th step (``view_<name>``, read by
    :func:`load_view` without decompressing the full-rate arrays);
``summary.json``
    ``{"methods": [...], "runs": [...]}``, one :class:`RunEntry` per run, in execution order
    (deterministic), and ``"warnings": [...]`` when the stage had any (e.g. ``sim.cases`` matching
    nothing), which the report shows;
``timings.json``
    wall time and real-time factor per run (the only non-deterministic file);
``networks/incremental_nn.npz``
    the incremental network after the last skill (:meth:`idmp.control.IncrementalRBF.state`).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from idmp.control import ControllerKind
from pipeline.geometry.scene_kind import SceneKind
from pipeline.runtime import artifacts

SUMMARY = "summary.json"
TIMINGS = "timings.json"
NETWORK = "networks/incremental_nn.npz"
FLAGS = ("completed", "diverged", "violated", "collisions", "has_obstacle")
RUN_ARRAYS = (
    "t",
    "x_plan",
    "x_cmd",
    "x_exec",
    "q_d",
    "q",
    "e",
    "lower",
    "upper",
    "tau",
    "contact_force",
    "clearance",
)

#: The controllers that execute the skills: the library's, plus ``incremental_nn_scratch``, the
#: incremental controller started from an empty network every time (what weight reuse is compared with).
Controller = enum.StrEnum(  # type: ignore[misc]
    "Controller",
    {**{k.name: k.value for k in ControllerKind}, "incremental_nn_scratch": "incremental_nn_scratch"},
    module=__name__,
)
Controller.__doc__ = "A controller of the ``simulate`` stage (``controller.methods``)."

#: The controller the paper's claims are about (experiments 2 and 3).
PAPER_CONTROLLER = Controller.incremental_nn


def library_kind(controller: Any) -> ControllerKind:
    """The library controller a pipeline controller runs (scratch is the incremental one)."""
    c = Controller(controller)
    return (
        ControllerKind.incremental_nn if c is Controller.incremental_nn_scratch else ControllerKind(c.value)
    )


@dataclass(kw_only=True)
class RunEntry:
    """One executed run.

    Attributes
    ----------
    case : str
        The executed trajectory's name (``blocks_3_t4``: skill ``blocks_3`` at target 4).
    skill : str
        The case of the skill that was executed.
    controller : Controller
    file : str
        The run's arrays, relative to the stage directory.
    scene : SceneKind
        The world it ran in: the writing plane, or the plane and the obstacle.
    n_blocks : int or None
        Obstacle height of the scene.
    target_index : int or None
        Which of experiment 3's nine targets the skill was generalised to.
    goal : list of float
        The planned goal, task frame, metres.
    samples, completed, diverged, violated, collisions, centres : run outcome
        ``centres``: the network's size after the run (0 without a network).
    reused_from : str or None
        ``incremental_nn``: the trajectory whose learned network this run started from
        (``"stored skill"``: the network stored with the skill the run grows).
    time_scale : float
        How many times slower than planned the skill was executed, to keep the nominal torque within
        ``sim.torque_budget`` (``sim.time_scaling``; 1: as planned).
    peak_torque : float or None
        The largest nominal joint torque of the plan as executed, N m (None in a summary written before
        it was recorded).
    pen_bound : float or None
        ``controller.pen_bound``: the envelope was fitted to the plan so that inside it the pen is within
        this distance of the plan, m (None: the fixed envelope of ``controller.envelope``).
    """

    case: str
    skill: str
    controller: Controller
    file: str
    scene: SceneKind
    n_blocks: int | None
    target_index: int | None
    goal: list[float]
    samples: int
    completed: bool
    diverged: bool
    violated: bool
    collisions: int
    centres: int
    reused_from: str | None
    time_scale: float = 1.0
    peak_torque: float | None = None
    pen_bound: float | None = None


def target_case(skill: str, k: int) -> str:
    """The name of a skill generalised to experiment 3's target ``k`` (k = 0..8 by y)."""
    return f"{skill}_t{k}"


#: The arrays the recording draws, at its lower rate (``sim.record_hz``).
VIEW_ARRAYS = ("t", "x_plan", "x_cmd", "x_exec", "e", "lower", "upper", "tau", "contact_force")
_VIEW = "view_"


def view_arrays(arrays: Mapping[str, np.ndarray], every: int) -> dict[str, np.ndarray]:
    """The recording's copy of a run's arrays: :data:`VIEW_ARRAYS` every ``every``-th step, to be saved
    beside them (``save_run(path, {**arrays, **view_arrays(arrays, every)}, flags)``)."""
    view = {_VIEW + k: np.asarray(arrays[k])[::every] for k in VIEW_ARRAYS}
    return {**view, _VIEW + "every": np.array(every)}


def load_view(path: Path, every: int) -> dict[str, np.ndarray]:
    """:data:`VIEW_ARRAYS` of a run every ``every``-th step: the saved copy where the run has one made
    at that rate (a small read: the full-rate arrays are most of the file), else decimated from them."""
    with np.load(path, allow_pickle=False) as npz:
        saved = _VIEW + "every" in npz.files and int(npz[_VIEW + "every"]) == every
        return {k: npz[_VIEW + k] if saved else npz[k][::every] for k in VIEW_ARRAYS}


def run_file(case: str, controller: str) -> str:
    return f"{case}__{controller}.npz"


def save_run(path: Path, arrays: Mapping[str, np.ndarray], flags: Mapping[str, int]) -> Path:
    # ascontiguousarray would turn a 0-d scalar (force_gain) into shape (1,)
    payload = {k: np.ascontiguousarray(v) if np.ndim(v) else np.asarray(v) for k, v in arrays.items()}
    payload["flags"] = np.array([int(flags[f]) for f in FLAGS], dtype=np.int64)
    payload["flag_names"] = np.array(FLAGS)
    # Uncompressed: a run's float arrays shrink only by a fifth under zlib, for the time of compressing
    # on every write and decompressing on every read (docs/performance.md).
    return artifacts.write_with(path, lambda tmp: np.savez(tmp, **payload))


def load_run(path: Path) -> dict[str, Any]:
    """A run's arrays, with ``flags`` unpacked into named entries."""
    with np.load(path, allow_pickle=False) as npz:
        out = {k: npz[k] for k in npz.files if not k.startswith(_VIEW)}
    out.update({str(n): int(v) for n, v in zip(out["flag_names"], out["flags"])})
    return out


def save_summary(
    out: Path, methods: Sequence[str], runs: Sequence[RunEntry], warnings: Sequence[str] = ()
) -> Path:
    """``summary.json``; ``warnings`` are written only when there are some (the file is unchanged
    otherwise)."""
    payload: dict[str, Any] = {"methods": list(methods), "runs": list(runs)}
    if warnings:
        payload["warnings"] = list(warnings)
    return artifacts.save_json(out / SUMMARY, payload)


def load_summary(stage_dir: Path) -> tuple[list[str], list[RunEntry]]:
    raw = artifacts.load_json(stage_dir / SUMMARY)
    entries = [
        RunEntry(**{**r, "controller": Controller(r["controller"]), "scene": SceneKind(r["scene"])})
        for r in raw["runs"]
    ]
    return list(raw["methods"]), entries


def load_warnings(stage_dir: Path) -> list[str]:
    """The stage's warnings ([] when it had none)."""
    return list(artifacts.load_json(stage_dir / SUMMARY).get("warnings", []))


def load_timings(stage_dir: Path) -> dict[str, Any]:
    return artifacts.load_json(stage_dir / TIMINGS)
