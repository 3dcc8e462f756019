"""The method's values checked when the configuration is composed, before any stage runs.

The schema (:mod:`pipeline.config`) refuses unknown keys and wrong types; :func:`validate` refuses
values out of range, with a message that names the key, the value and what is allowed::

    align.cutoff_hz = -5: expected > 0 Hz

Every numeric and enumeration key of ``align, dmp, idmp, controller, sim, exp`` has a rule in
:data:`RULES`, decided from the code that uses it; a key the library checks itself has the library's
range (its check is named beside the rule, and ``tests/test_config_checks.py`` confirms the library
refuses the same values).  :data:`RELATIONS` are the checks between keys (``savgol_order <
savgol_window``, ``Lambda > kappa``).  Enumerations typed by the schema are refused by Hydra first;
their rules here also cover a ``params_file``.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

import idmp
from pipeline.config import Goals, OnTruncated, SceneKind, StampSource
from pipeline.contracts.plan import Kind
from pipeline.contracts.runs import Controller
from pipeline.logs.shapes import parse_field
from pipeline.processing.preprocess import DERIVATIVES, TRIMS
from pipeline.robots.haptic_devices import DEVICES
from pipeline.runtime.errors import ConfigError
from pipeline.sim.placement import Anchor

__all__ = ["RELATIONS", "RULES", "Rule", "validate"]


@dataclass(frozen=True)
class Rule:
    """What one key accepts: ``ok(value)``, and ``expected``, the range in words."""

    expected: str
    ok: Callable[[Any], bool]


def _real(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def positive(unit: str = "") -> Rule:
    """A finite number > 0 (the library's ``check_positive``)."""
    return Rule(f"> 0{_unit(unit)}", lambda v: _real(v) and v > 0)


def at_least(low: float, unit: str = "") -> Rule:
    """A finite number >= ``low``."""
    return Rule(f">= {low:g}{_unit(unit)}", lambda v: _real(v) and v >= low)


def finite(unit: str = "") -> Rule:
    return Rule(f"a finite number{_unit(unit)}", _real)


def interval(low: float, high: float, *, closed_low: bool, closed_high: bool = False, unit: str = "") -> Rule:
    """A finite number between ``low`` and ``high``, each end included or not."""
    text = f"in {'[' if closed_low else '('}{low:g}, {high:g}{']' if closed_high else ')'}{_unit(unit)}"

    def ok(v: Any) -> bool:
        return _real(v) and (v >= low if closed_low else v > low) and (v <= high if closed_high else v < high)

    return Rule(text, ok)


def integer(low: int) -> Rule:
    """An integer >= ``low`` (the library's ``check_count``)."""
    return Rule(f"an integer >= {low}", lambda v: _int(v) and v >= low)


def odd(low: int) -> Rule:
    return Rule(f"an odd integer >= {low}", lambda v: _int(v) and v >= low and v % 2 == 1)


def one_of(choices: Iterable[Any]) -> Rule:
    """One of ``choices`` (an enum's values, or strings)."""
    values = [c.value if isinstance(c, enum.Enum) else c for c in choices]
    return Rule(
        f"one of {', '.join(map(str, values))}",
        lambda v: (v.value if isinstance(v, enum.Enum) else v) in values,
    )


def optional(rule: Rule) -> Rule:
    """null, or what ``rule`` accepts."""
    return Rule(f"null or {rule.expected}", lambda v: v is None or rule.ok(v))


def each(rule: Rule, *, length: int | None = None, distinct: bool = False) -> Rule:
    """A list whose every element ``rule`` accepts (of ``length`` elements; no repeats)."""
    text = f"a list of {length} values, each {rule.expected}" if length else f"a list, each {rule.expected}"
    text += ", without repeats" if distinct else ""

    def ok(v: Any) -> bool:
        if not isinstance(v, (list, tuple)) or (length is not None and len(v) != length):
            return False
        keys = [x.value if isinstance(x, enum.Enum) else x for x in v]
        return all(rule.ok(x) for x in v) and (not distinct or len(set(keys)) == len(keys))

    return Rule(text, ok)


def field_path() -> Rule:
    """A dotted message field with optional ``[i]`` indices (:func:`pipeline.logs.shapes.parse_field`)."""

    def ok(v: Any) -> bool:
        try:
            parse_field(str(v))
        except ValueError:
            return False
        return True

    return Rule("a field path such as 'data', 'buttons[0]' or 'state.pose'", ok)


def values_of(rule: Rule) -> Rule:
    """A mapping whose every value ``rule`` accepts."""
    return Rule(
        f"a mapping to {rule.expected}", lambda v: isinstance(v, dict) and all(map(rule.ok, v.values()))
    )


#: Joints of the simulated arm (``pipeline/sim/phantom.urdf``): q_d has 3, z = (q_d, q_d') 6.
N_JOINTS = 3

#: Every checked key and its rule.  "lib:" names the library's own check of the same range.
RULES: dict[str, Rule] = {
    # -- data (pipeline.logs.reader.read_log, pipeline.processing.segment) --
    "data.button_field": field_path(),
    "data.pose_field": optional(field_path()),
    "data.position_scale": positive("m per unit"),
    "data.kinematics": optional(one_of(sorted(DEVICES))),  # lib: kinematics.device
    "data.msg_paths": each(Rule("an existing directory or .msg file", lambda v: Path(str(v)).exists())),
    "data.min_samples": integer(1),
    "data.stamp": one_of(StampSource),
    "data.on_truncated": one_of(OnTruncated),
    "data.demos": optional(each(integer(0), distinct=True)),
    "data.cases": optional(
        each(Rule("a case name", lambda v: isinstance(v, str) and v != ""), distinct=True)
    ),
    # -- align (pipeline.processing.preprocess.align) --
    "align.max_gap": positive("s"),  # an interval above it is refused: 0 would refuse every log
    "align.cutoff_hz": positive("Hz"),  # scipy.signal.butter; not below Nyquist: the filter is skipped
    "align.filter_order": integer(1),  # scipy.signal.butter's N
    "align.idle_speed": at_least(0, "m/s"),
    "align.trim": one_of(TRIMS),
    "align.rest_tol": at_least(0, "m"),  # 0: no rest is ever recognised, nothing trimmed
    "align.n_samples": integer(3),  # lib: idmp.validation.check_time needs 3 samples
    "align.derivative": one_of(DERIVATIVES),
    "align.savgol_window": odd(1),  # scipy.signal.savgol_filter's window_length (the code rounds up)
    "align.savgol_order": integer(2),  # deriv=2 of a lower order is identically 0
    # -- dmp (idmp.DMP, idmp.DMPPlus) --
    "dmp.n_kernels": integer(1),  # lib: check_count(n_kernels)
    "dmp.K": positive(),  # lib: check_positive(K)
    "dmp.D": positive(),  # lib: check_positive(D)
    "dmp.o": positive(),  # lib: check_positive(o)
    "dmp.placement": one_of(idmp.Placement),  # lib: check_choice
    "dmp.overlap": interval(0, 1, closed_low=False),  # lib: DMP.__init__
    "dmp.scaling": one_of(idmp.Scaling),  # lib: check_choice
    "dmp.seed": integer(0),  # numpy.random.default_rng refuses negative seeds
    "dmp.truncation": positive(),  # lib: check_positive(truncation)
    # -- idmp (idmp.IDMP) --
    "idmp.max_increments": integer(0),  # lib: check_count(max_increments, minimum=0)
    "idmp.tol": optional(positive("m")),  # lib: check_positive(tol)
    "idmp.zeta": one_of(idmp.Zeta),  # lib: check_choice
    "idmp.feature_scale": positive(),  # lib: check_positive(feature_scale)
    "idmp.seed": integer(0),  # default_rng([seed, j])
    # -- controller (idmp.control) --
    "controller.methods": each(one_of(Controller), distinct=True),
    "controller.envelope.v0": positive("rad"),  # lib: Envelope (v0 >= vinf > 0)
    "controller.envelope.vinf": positive("rad"),  # lib: Envelope
    "controller.envelope.kappa": at_least(0, "1/s"),  # lib: Envelope (kappa >= 0)
    "controller.envelope.k1": positive(),  # lib: Envelope (k1, k2 > 0)
    "controller.envelope.k2": positive(),  # lib: Envelope
    "controller.nn.Lambda": positive("1/s"),  # lib: AdaptiveNNController (Lambda > kappa, RELATIONS)
    "controller.nn.K_tau": at_least(0, "N m s/rad"),
    "controller.nn.k_b": at_least(0, "N m rad"),
    "controller.nn.xi_max": interval(0, 1, closed_low=False),  # F = k_b xi / (b (1 - xi^2))
    "controller.nn.gamma": at_least(0),
    "controller.nn.k_s": at_least(0),
    "controller.nn.robust_u": at_least(0, "N m"),
    "controller.nn.robust_varpi": positive("N m rad/s"),  # divides: u tanh(u delta / varpi)
    "controller.nn.widths": each(positive(), length=2 * N_JOINTS),  # lib: IncrementalRBF (widths > 0)
    "controller.nn.add_radius": positive("widths"),
    "controller.nn.s_min": interval(0, 1, closed_low=True),  # features are <= 1: 1 would drop them all
    "controller.nn.n_lattice": integer(1),
    "controller.pd.kp": at_least(0, "N m/rad"),
    "controller.pd.kd": at_least(0, "N m s/rad"),
    "controller.computed_torque.kp": at_least(0, "1/s^2"),
    "controller.computed_torque.kd": at_least(0, "1/s"),
    # -- sim (pipeline.sim.execute) --
    "sim.scene": one_of(SceneKind),
    "sim.goals": one_of(Goals),
    "sim.anchor": one_of(Anchor),
    "sim.dt": positive("s"),
    "sim.model_error": interval(0, 1, closed_low=True),  # factors 1 +- model_error must stay > 0
    "sim.model_seed": integer(0),
    "sim.q0_offset": each(finite("rad"), length=N_JOINTS),
    "sim.tau_max": positive("N m"),
    "sim.max_error": positive("rad"),
    "sim.check_every": integer(1),
    "sim.solver_iterations": integer(1),
    "sim.placement.translation": each(finite("m"), length=3),
    "sim.placement.yaw": finite("rad"),
    "sim.placement.scale": positive(),
    "sim.contact.stiffness": positive("N/m"),
    "sim.contact.damping": at_least(0, "N s/m"),
    "sim.contact.friction": at_least(0),
    "sim.contact.force_error": at_least(-1),  # F^_e = (1 + force_error) F_e >= 0
    "sim.contact.press_depth": optional(at_least(0, "m")),
    "sim.contact.contact_tol": at_least(0, "m"),
    "sim.contact.contact_band": at_least(0, "m"),
    "sim.record_hz": positive("Hz"),
    "sim.first_window": positive("s"),
    # -- exp (the plan: pipeline.stages.align.make_plan) --
    "exp.kind": one_of(Kind),
    "exp.fit_demo": integer(0),
    "exp.n_kernels": each(integer(1), distinct=True),  # lib: check_count; cases "<case>.k<n>" must differ
    "exp.placements": each(one_of(idmp.Placement), distinct=True),
    "exp.dmp_plus_solvers": each(one_of(idmp.Solver), distinct=True),
    "exp.blocks": values_of(integer(1)),  # pipeline.geometry.obstacle: at least one cube
}

#: (key, value, expected) of a value out of range.
Problem = tuple[str, Any, str]


def _savgol(cfg: DictConfig) -> Iterable[Problem]:
    a = cfg.align
    if _int(a.savgol_order) and _int(a.savgol_window) and a.savgol_order >= a.savgol_window:
        yield "align.savgol_order", a.savgol_order, f"< align.savgol_window ({a.savgol_window})"
    # the window used is the largest odd number <= n_samples (and <= savgol_window): above the order
    need = a.savgol_order + 1 + a.savgol_order % 2 if _int(a.savgol_order) else 0
    if a.derivative == "savgol" and _int(a.n_samples) and a.n_samples < need:
        yield (
            "align.n_samples",
            a.n_samples,
            f"an integer >= {need} (the Savitzky-Golay window must exceed align.savgol_order, "
            f"{a.savgol_order})",
        )


def _envelope(cfg: DictConfig) -> Iterable[Problem]:
    env, nn = cfg.controller.envelope, cfg.controller.nn
    if _real(env.v0) and _real(env.vinf) and env.v0 < env.vinf:  # lib: Envelope
        yield "controller.envelope.v0", env.v0, f">= controller.envelope.vinf ({env.vinf:g} rad)"
    if _real(nn.Lambda) and _real(env.kappa) and nn.Lambda <= env.kappa:  # lib: AdaptiveNNController
        yield "controller.nn.Lambda", nn.Lambda, f"> controller.envelope.kappa ({env.kappa:g} 1/s)"


#: Checks between keys.
RELATIONS: tuple[Callable[[DictConfig], Iterable[Problem]], ...] = (_savgol, _envelope)

_MISSING = object()


def _show(v: Any) -> str:
    if isinstance(v, enum.Enum):
        return str(v.value)
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(map(_show, v)) + "]"
    return str(v)


def problems(cfg: DictConfig) -> list[str]:
    """Every value of ``cfg`` out of its range, as ``"<key> = <value>: expected <range>"``."""
    found: list[Problem] = []
    for key, rule in RULES.items():
        value = OmegaConf.select(cfg, key, default=_MISSING)
        if value is _MISSING:
            continue
        if OmegaConf.is_config(value):
            value = OmegaConf.to_container(value, resolve=True)
        if not rule.ok(value):
            found.append((key, value, rule.expected))
    bad = {k for k, _, _ in found}
    for relation in RELATIONS:
        found += [p for p in relation(cfg) if p[0] not in bad]
    return [f"{key} = {_show(value)}: expected {expected}" for key, value, expected in found]


def validate(cfg: DictConfig) -> None:
    """Refuse a configuration with a value out of range.

    Raises
    ------
    ConfigError
        Naming every such key, its value and its allowed range, one per line.
    """
    found = problems(cfg)
    if found:
        raise ConfigError(found[0] if len(found) == 1 else "\n  ".join(["invalid values:", *found]))
