"""Argument checks shared by the library's public functions.

Each failure is a ValueError that says what is wrong -- a :class:`~idmp.errors.ParameterError` for a
parameter out of range, a plain ValueError for bad data.
"""

from __future__ import annotations

import enum
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import ParameterError


@dataclass(frozen=True)
class Demo:
    """One validated demonstration: time from 0, positions, optional derivatives."""

    t: np.ndarray  # (T,)
    x: np.ndarray  # (T, d)
    xd: np.ndarray | None
    xdd: np.ndarray | None


def check_time(t, name: str = "t") -> np.ndarray:
    """Sample times as a float array, checked.

    Parameters
    ----------
    t : array_like, shape (T,)
        Sample times: at least 3, finite and strictly increasing.
    name : str
        The argument's name in the error messages.

    Returns
    -------
    ndarray, shape (T,)
        ``t`` as floats.

    Raises
    ------
    ValueError
        Naming the first offending sample.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array of sample times, got shape {t.shape}")
    if t.size < 3:
        raise ValueError(f"{name} needs at least 3 samples, got {t.size}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{name} contains NaN or inf at index {int(np.flatnonzero(~np.isfinite(t))[0])}")
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0])
        raise ValueError(
            f"{name} must be strictly increasing, but "
            f"{name}[{i + 1}] = {t[i + 1]!r} <= {name}[{i}] = {t[i]!r}"
        )
    return t


def check_trajectory(x, n_samples: int, name: str = "x") -> np.ndarray:
    """Samples of a trajectory as a float array of shape (T, d), checked.

    Parameters
    ----------
    x : array_like, shape (T, d) or (T,)
        Finite samples, one row per sample time; a 1-D array is one dimension.
    n_samples : int
        The number of sample times ``T`` the rows must match.
    name : str
        The argument's name in the error messages.

    Returns
    -------
    ndarray, shape (T, d)
        ``x`` as floats, 2-D.

    Raises
    ------
    ValueError
        For a wrong shape, or naming the first sample that holds NaN or inf.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2 or x.shape[0] != n_samples:
        raise ValueError(f"{name} must have shape (T, d) = ({n_samples}, d) to match t, got {x.shape}")
    if not np.all(np.isfinite(x)):
        row = int(np.flatnonzero(~np.all(np.isfinite(x), axis=1))[0])
        raise ValueError(f"{name} contains NaN or inf at sample {row}")
    return x


def check_demos(t, x, xd=None, xdd=None) -> list[Demo]:
    """Normalise one demonstration or lists of them into validated :class:`Demo` records.

    Several demonstrations are given as lists (``t`` may then be one array shared by all). All must
    have the same number of dimensions.
    """
    several = isinstance(x, (list, tuple))
    xs = list(x) if several else [x]
    if not xs:
        raise ValueError("no demonstrations given: x is an empty list")
    ts = list(t) if isinstance(t, (list, tuple)) else [t] * len(xs)
    if len(ts) != len(xs):
        raise ValueError(f"got {len(ts)} time arrays for {len(xs)} demonstrations")

    def per_demo(arg, label):
        if arg is None:
            return [None] * len(xs)
        items = list(arg) if several else [arg]
        if len(items) != len(xs):
            raise ValueError(f"got {len(items)} {label} arrays for {len(xs)} demonstrations")
        return items

    demos = []
    for k, (tk, xk, xdk, xddk) in enumerate(zip(ts, xs, per_demo(xd, "xd"), per_demo(xdd, "xdd"))):
        label = f"[{k}]" if several else ""
        tk = check_time(tk, f"t{label}")
        xk = check_trajectory(xk, tk.size, f"x{label}")
        xdk = None if xdk is None else check_trajectory(xdk, tk.size, f"xd{label}")
        xddk = None if xddk is None else check_trajectory(xddk, tk.size, f"xdd{label}")
        for arr, nm in ((xdk, "xd"), (xddk, "xdd")):
            if arr is not None and arr.shape != xk.shape:
                raise ValueError(f"{nm}{label} has shape {arr.shape}, expected {xk.shape} like x{label}")
        demos.append(Demo(tk - tk[0], xk, xdk, xddk))
    dims = {d.x.shape[1] for d in demos}
    if len(dims) > 1:
        raise ValueError(f"demonstrations differ in dimension: {sorted(dims)}")
    return demos


def check_point(p, d: int, name: str) -> np.ndarray:
    """A point of the skill's space (a start or a goal) as a flat float array, checked.

    Parameters
    ----------
    p : array_like
        ``d`` finite numbers, in any shape.
    d : int
        The skill's dimension.
    name : str
        The argument's name in the error messages.

    Returns
    -------
    ndarray, shape (d,)

    Raises
    ------
    ValueError
        For a wrong number of elements, or NaN or inf.
    """
    p = np.asarray(p, dtype=float).reshape(-1)
    if p.size != d:
        raise ValueError(f"{name} must have {d} elements (the skill's dimension), got {p.size}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} contains NaN or inf: {p}")
    return p


def check_positive(value, name: str) -> float:
    """``value`` as a float, which must be finite and greater than zero.

    Raises
    ------
    ParameterError
        Naming ``name``, otherwise.
    """
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ParameterError(f"{name} must be a positive number, got {value!r}")
    return value


def check_count(value, name: str, minimum: int = 1) -> int:
    """``value`` as an int, which must be a whole number (not a bool) of at least ``minimum``.

    Raises
    ------
    ParameterError
        Naming ``name``, otherwise.
    """
    if isinstance(value, bool) or int(value) != value or value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_choice(value, name: str, choices: type[enum.Enum], why: str = "") -> str:
    """``value`` (a member of the str-valued enum ``choices``, or its value) as a plain ``str``.

    Plain strings are what models store and save, so files do not depend on the enum classes.
    """
    try:
        return choices(value).value
    except (ValueError, TypeError):
        names = ", ".join(repr(member.value) for member in choices)
        raise ParameterError(f"{name} must be one of {names}{why}, got {value!r}") from None


def keyword_default(function: Callable, name: str) -> Any:
    """The default of parameter ``name`` of ``function``: a wrapper takes it from there, not a copy."""
    return inspect.signature(function).parameters[name].default
