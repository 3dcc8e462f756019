"""The method's values checked when the configuration is composed, before any stage runs.

The schema (:mod:`pipeline.config.schema`) refuses unknown keys and wrong types; :func:`validate`
refuses values out of range, with a message that names the key, the value and what is allowed::

    align.cutoff_hz = -5: expected > 0 Hz

Each range is a rule on its schema field (:mod:`pipeline.runtime.ranges`); :func:`rules` collects them
by walking the schema, nested sections included, so a new ranged field is checked (and tested) where it
is declared.  A field the library checks itself has a rule that calls the library's check.
:data:`RELATIONS` are the checks between keys (``savgol_order < savgol_window``, ``Lambda > kappa``).
Enumerations typed by the schema are refused by Hydra first; their rules also cover a ``params_file``.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import math
import typing
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pipeline.config.schema import Config
from pipeline.processing.preprocess import AUTO_SAMPLES
from pipeline.runtime.errors import ConfigError
from pipeline.runtime.ranges import Rule, rule_of

__all__ = ["RELATIONS", "Relation", "Rule", "problems", "rules", "schema_fields", "validate"]


def schema_fields(schema: type = Config, prefix: str = "") -> Iterator[tuple[str, dataclasses.Field, Any]]:
    """Every field of ``schema`` that is not itself a section: its dotted key, the field and its type.

    Parameters
    ----------
    schema : type
        A dataclass; a field whose type is a dataclass is a section, walked in turn.
    prefix : str
        Prepended to the keys (``"controller.nn."``).
    """
    types = typing.get_type_hints(schema)
    for f in dataclasses.fields(schema):
        if dataclasses.is_dataclass(types[f.name]):
            yield from schema_fields(types[f.name], f"{prefix}{f.name}.")
        else:
            yield f"{prefix}{f.name}", f, types[f.name]


@functools.cache
def rules() -> dict[str, Rule]:
    """The rule of every ranged field of the schema, by dotted key, in the schema's order."""
    return {key: rule for key, f, _ in schema_fields() if (rule := rule_of(f)) is not None}


#: (key, value, expected) of a value out of range.
Problem = tuple[str, Any, str]


def _real(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class Relation:
    """A check between keys, made only when each of its ``keys`` is within its own range (a value already
    refused would only add a second, derived refusal)."""

    keys: tuple[str, ...]
    check: Callable[[DictConfig], Iterable[Problem]]


def _savgol_order(cfg: DictConfig) -> Iterable[Problem]:
    a = cfg.align
    if a.savgol_order >= a.savgol_window:
        yield "align.savgol_order", a.savgol_order, f"< align.savgol_window ({a.savgol_window})"


def _savgol_samples(cfg: DictConfig) -> Iterable[Problem]:
    # the window used is the largest odd number <= n_samples (and <= savgol_window): above the order
    a = cfg.align
    need = a.savgol_order + 1 + a.savgol_order % 2
    if a.derivative == "savgol" and a.n_samples != AUTO_SAMPLES and a.n_samples < need:
        yield (
            "align.n_samples",
            a.n_samples,
            f"an integer >= {need} (the Savitzky-Golay window must exceed align.savgol_order, "
            f"{a.savgol_order})",
        )


def _envelope_scales(cfg: DictConfig) -> Iterable[Problem]:
    env = cfg.controller.envelope
    if env.v0 < env.vinf:  # lib: Envelope
        yield "controller.envelope.v0", env.v0, f">= controller.envelope.vinf ({env.vinf:g} rad)"


def _lambda_above_kappa(cfg: DictConfig) -> Iterable[Problem]:
    kappa, lam = cfg.controller.envelope.kappa, cfg.controller.nn.Lambda
    # the library also takes one Lambda per joint; a list is left to its own check
    if _real(lam) and lam <= kappa:  # lib: AdaptiveNNController
        yield "controller.nn.Lambda", lam, f"> controller.envelope.kappa ({kappa:g} 1/s)"


#: Checks between keys.  A list of its own, not rules on fields: each spans two keys (two sections for
#: Lambda > kappa), and the library's check of the pair (Envelope, AdaptiveNNController) cannot say which
#: key to name.
RELATIONS: tuple[Relation, ...] = (
    Relation(("align.savgol_order", "align.savgol_window"), _savgol_order),
    Relation(("align.savgol_order", "align.n_samples", "align.derivative"), _savgol_samples),
    Relation(("controller.envelope.v0", "controller.envelope.vinf"), _envelope_scales),
    Relation(("controller.nn.Lambda", "controller.envelope.kappa"), _lambda_above_kappa),
)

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
    for key, rule in rules().items():
        value = OmegaConf.select(cfg, key, default=_MISSING)
        if value is _MISSING:
            continue
        if OmegaConf.is_config(value):
            value = OmegaConf.to_container(value, resolve=True)
        if not rule.ok(value):
            found.append((key, value, rule.expected))
    refused = {key for key, _, _ in found}
    for relation in RELATIONS:
        if refused.isdisjoint(relation.keys):
            found += relation.check(cfg)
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
