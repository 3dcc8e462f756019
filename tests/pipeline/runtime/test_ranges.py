"""Range rules: each refuses its own example, travels with its dataclass field, and a library-checked
range is the library's, in the library's words."""

from __future__ import annotations

import dataclasses
import enum

import pytest

import idmp
from pipeline.runtime.ranges import (
    Rule,
    at_least,
    each,
    finite,
    integer,
    interval,
    library,
    odd,
    one_of,
    optional,
    positive,
    ranged,
    rule_of,
    values_of,
)


class Colour(enum.StrEnum):
    red = "red"
    unknown = "unknown"  # the name one_of would pick as its refused example


RULES = {
    "positive": positive("s"),
    "at_least": at_least(-1),
    "finite": finite(),
    "open interval": interval(0, 1, closed_low=False),
    "closed interval": interval(0, 1, closed_low=True, closed_high=True),
    "integer": integer(3),
    "odd": odd(1),
    "one_of": one_of(Colour),
    "optional": optional(integer(0)),
    "each": each(positive(), length=2, distinct=True),
    "values_of": values_of(integer(1)),
    "library": library(lambda n: idmp.DMP(n_kernels=n), bad=0),
}


@pytest.mark.parametrize("name", sorted(RULES))
def test_every_rule_refuses_its_own_example(name: str) -> None:
    assert not RULES[name].ok(RULES[name].bad)


@pytest.mark.parametrize(
    "rule, inside, outside, expected",
    [
        (positive("Hz"), [1e-9, 20], [0, -1, float("nan"), float("inf"), True, "5"], "> 0 Hz"),
        (interval(0, 1, closed_low=True), [0, 0.5], [1, -0.1], "in [0, 1)"),
        (odd(1), [1, 15], [14, 0, 15.0], "an odd integer >= 1"),
        (one_of(Colour), ["red", Colour.red], ["blue", None], "one of red, unknown"),
        (optional(at_least(0, "m")), [None, 0.0], [-1e-3], "null or >= 0 m"),
        (
            each(integer(1), distinct=True),
            [[], [1, 2]],
            [[1, 1], [0], 5],
            "a list, each an integer >= 1, without repeats",
        ),
        (each(finite("m"), length=3), [[0, 0, 0]], [[0, 0]], "a list of 3 values, each a finite number m"),
        (values_of(integer(1)), [{}, {"a": 2}], [{"a": 0}, [1]], "a mapping to an integer >= 1"),
    ],
)
def test_rules_accept_and_refuse(rule: Rule, inside: list, outside: list, expected: str) -> None:
    assert [v for v in inside if not rule.ok(v)] == []
    assert [v for v in outside if rule.ok(v)] == []
    assert rule.expected == expected


def test_one_of_offers_a_refused_example_whatever_the_choices() -> None:
    assert one_of(Colour).bad not in {c.value for c in Colour}


@pytest.mark.parametrize(
    "check, bad, expected",
    [
        (lambda n: idmp.DMP(n_kernels=n), 0, "an integer >= 1"),
        (lambda v: idmp.DMP(overlap=v), 1.0, "in (0, 1)"),
        (lambda v: idmp.DMP(K=v), 0.0, "a positive number"),
        (lambda p: idmp.DMP(placement=p), "grid", "one of 'time', 'random'"),
    ],
)
def test_a_library_rule_speaks_the_librarys_words(check, bad, expected: str) -> None:
    rule = library(check, bad=bad)
    assert rule.expected == expected
    assert not rule.ok(bad) and not rule.ok("abc")  # a value the library cannot convert is refused too
    assert library(check, bad=bad, expected="> 0").expected == "> 0"


def test_a_library_rule_refuses_an_example_the_library_accepts() -> None:
    with pytest.raises(ValueError, match=r"^the library accepts 5, the example of a value it should refuse$"):
        library(lambda n: idmp.DMP(n_kernels=n), bad=5)


def test_ranged_attaches_the_rule_and_copies_a_mutable_default() -> None:
    rule = each(integer(0))

    @dataclasses.dataclass
    class Section:
        counts: list[int] = ranged([1, 2], rule)
        rate: float = ranged(2.0, positive())
        name: str = "free"

    a, b = Section(), Section()
    a.counts.append(3)
    assert b.counts == [1, 2] and b.rate == 2.0
    fields = {f.name: f for f in dataclasses.fields(Section)}
    assert rule_of(fields["counts"]) is rule and rule_of(fields["name"]) is None
