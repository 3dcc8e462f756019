"""Range rules of configuration fields, attached to the fields themselves.

A :class:`Rule` says what one field accepts, in code (``ok``) and in words (``expected``), and offers
one value it refuses (``bad``), so that a test can try every rule with no table of its own.
:func:`ranged` puts a rule into a dataclass field's metadata, where :func:`rule_of` finds it again;
:func:`pipeline.config.validation.validate` walks the schema's fields and checks each one that has a
rule.  A field the library checks itself gets :func:`library`, which calls that check.

The rules live here, in the lowest layer, because both the schema (:mod:`pipeline.config`) and the
preprocessing parameters it reuses (:class:`pipeline.processing.preprocess.AlignParams`) attach them.
"""

from __future__ import annotations

import copy
import dataclasses
import enum
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from idmp.errors import ParameterError

__all__ = [
    "Rule",
    "at_least",
    "each",
    "finite",
    "integer",
    "interval",
    "library",
    "odd",
    "one_of",
    "optional",
    "or_value",
    "positive",
    "ranged",
    "rule_metadata",
    "rule_of",
    "values_of",
]

#: The key of a field's rule in its dataclass metadata.
RULE_KEY = "range_rule"


@dataclass(frozen=True)
class Rule:
    """What one field accepts.

    Attributes
    ----------
    expected : str
        The range in words, as a refusal shows it: ``align.cutoff_hz = -5: expected > 0 Hz``.
    ok : callable
        ``ok(value)`` is True when ``value`` (a plain Python value: number, string, list, dict or None)
        is in range.
    bad : Any
        One value the rule refuses, for the tests that try every rule.
    """

    expected: str
    ok: Callable[[Any], bool]
    bad: Any


def ranged(default: Any, rule: Rule) -> Any:
    """A dataclass field with ``default`` whose values ``rule`` checks.

    A list or dict default is copied for each instance (a dataclass refuses a shared mutable default).
    """
    if isinstance(default, (list, dict)):
        return dataclasses.field(default_factory=lambda: copy.deepcopy(default), metadata=rule_metadata(rule))
    return dataclasses.field(default=default, metadata=rule_metadata(rule))


def rule_metadata(rule: Rule | None) -> Mapping[str, Rule]:
    """The metadata of a field checked by ``rule`` (none when ``rule`` is None), for ``dataclasses.field``."""
    return {} if rule is None else {RULE_KEY: rule}


def rule_of(field: dataclasses.Field) -> Rule | None:
    """The rule attached to ``field`` by :func:`ranged` or :func:`rule_metadata`, or None."""
    return field.metadata.get(RULE_KEY)


def _real(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def _plain(v: Any) -> Any:
    return v.value if isinstance(v, enum.Enum) else v


def positive(unit: str = "") -> Rule:
    """A finite number > 0."""
    return Rule(f"> 0{_unit(unit)}", lambda v: _real(v) and v > 0, bad=0.0)


def at_least(low: float, unit: str = "") -> Rule:
    """A finite number >= ``low``."""
    return Rule(f">= {low:g}{_unit(unit)}", lambda v: _real(v) and v >= low, bad=low - 1.0)


def finite(unit: str = "") -> Rule:
    """Any finite number."""
    return Rule(f"a finite number{_unit(unit)}", _real, bad=math.inf)


def interval(low: float, high: float, *, closed_low: bool, closed_high: bool = False, unit: str = "") -> Rule:
    """A finite number between ``low`` and ``high``, each end included or not."""
    text = f"in {'[' if closed_low else '('}{low:g}, {high:g}{']' if closed_high else ')'}{_unit(unit)}"

    def ok(v: Any) -> bool:
        return _real(v) and (v >= low if closed_low else v > low) and (v <= high if closed_high else v < high)

    return Rule(text, ok, bad=float(high) + 1.0 if closed_high else float(high))


def integer(low: int) -> Rule:
    """An integer >= ``low``."""
    return Rule(f"an integer >= {low}", lambda v: _int(v) and v >= low, bad=low - 1)


def odd(low: int) -> Rule:
    """An odd integer >= ``low``."""
    even = low + 1 if low % 2 else low + 2
    return Rule(f"an odd integer >= {low}", lambda v: _int(v) and v >= low and v % 2 == 1, bad=even)


def one_of(choices: Iterable[Any]) -> Rule:
    """One of ``choices`` (an enum's members, or plain values); a member or its value is accepted."""
    values = [_plain(c) for c in choices]
    outside = "unknown"
    while outside in values:  # a refused example, whatever the choices are
        outside += "_"
    return Rule(f"one of {', '.join(map(str, values))}", lambda v: _plain(v) in values, bad=outside)


def or_value(value: str, rule: Rule) -> Rule:
    """The word ``value`` (``"auto"``), or what ``rule`` accepts."""
    return Rule(f"{value} or {rule.expected}", lambda v: v == value or rule.ok(v), bad=rule.bad)


def optional(rule: Rule) -> Rule:
    """null, or what ``rule`` accepts."""
    return Rule(f"null or {rule.expected}", lambda v: v is None or rule.ok(v), bad=rule.bad)


def each(rule: Rule, *, length: int | None = None, distinct: bool = False) -> Rule:
    """A list whose every element ``rule`` accepts (of ``length`` elements; no repeats)."""
    text = f"a list of {length} values, each {rule.expected}" if length else f"a list, each {rule.expected}"
    text += ", without repeats" if distinct else ""

    def ok(v: Any) -> bool:
        if not isinstance(v, (list, tuple)) or (length is not None and len(v) != length):
            return False
        keys = [_plain(x) for x in v]
        return all(rule.ok(x) for x in v) and (not distinct or len(set(keys)) == len(keys))

    return Rule(text, ok, bad=[rule.bad] * (length or 1))


def values_of(rule: Rule) -> Rule:
    """A mapping whose every value ``rule`` accepts."""
    return Rule(
        f"a mapping to {rule.expected}",
        lambda v: isinstance(v, dict) and all(map(rule.ok, v.values())),
        bad={"key": rule.bad},
    )


def _library_words(message: str) -> str:
    """The range in a :class:`~idmp.errors.ParameterError` message: ``"n_kernels must be an integer >= 1,
    got 0"`` -> ``"an integer >= 1"``; ``"overlap must lie in (0, 1), got 1.0"`` -> ``"in (0, 1)"``."""
    head = message.rsplit(", got ", 1)[0]
    for verb in (" must be ", " must lie ", " must "):
        if verb in head:
            return head.split(verb, 1)[1]
    return head


def library(check: Callable[[Any], object], *, bad: Any, expected: str | None = None) -> Rule:
    """A range the library checks itself: ``check(value)`` calls the library (a constructor with the
    value as one keyword), and the value is in range when the library raises no
    :class:`~idmp.errors.ParameterError`.

    ``expected`` defaults to the library's own words, read from its refusal of ``bad``; give it where
    the library's message is about several parameters at once.  A value of the wrong type, which the
    library cannot even convert (a ``ValueError`` or ``TypeError``), is out of range too.

    Raises
    ------
    ValueError
        When the library accepts ``bad``: the example would test nothing.
    """

    def ok(v: Any) -> bool:
        try:
            check(v)
        except (ValueError, TypeError):  # ParameterError is a ValueError
            return False
        return True

    try:
        check(bad)
    except ParameterError as refusal:
        words = _library_words(str(refusal))
    else:
        raise ValueError(f"the library accepts {bad!r}, the example of a value it should refuse")
    return Rule(expected or words, ok, bad=bad)
