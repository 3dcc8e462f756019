"""Optional compilation of the per-step kernels.

numba is optional: when it imports, the small array kernels of the control loop are compiled (the
1 kHz loop then spends its time in pybullet, not in numpy's per-call overhead); without it the same
Python/numpy source runs unchanged, only slower.  Set ``IDMP_NO_NUMBA=1`` to force the fallback.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable)

try:  # pragma: no cover - depends on the environment
    if os.environ.get("IDMP_NO_NUMBA"):
        raise ImportError
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    numba = None
    HAVE_NUMBA = False


def maybe_njit(fn: F | None = None, *, error_model: str = "python", cache: bool = True) -> F:
    """``numba.njit(cache=cache, error_model=error_model)(fn)`` when numba is available, else ``fn``.

    Without ``fn``, the decorator.

    ``error_model="numpy"`` makes a scalar division by zero give ``inf``/``nan`` as numpy's array
    arithmetic does (numba's default raises ``ZeroDivisionError``), for kernels that must behave like
    the array code they replace.  ``cache=False`` for a kernel that calls compiled functions of other
    modules: numba's disk cache is keyed on the kernel's own source file only, so a cached caller would
    keep running a callee's old code after the callee's module changes.
    """
    if fn is None:
        return lambda f: maybe_njit(f, error_model=error_model, cache=cache)  # type: ignore[return-value]
    if HAVE_NUMBA:
        return numba.njit(cache=cache, error_model=error_model)(fn)
    return fn


def specialised(fn: Callable, *example_args) -> Callable:
    """The compiled entry point of ``fn`` for the argument types of ``example_args``.

    Calling it skips numba's dispatcher (type inference of every argument on every call, about half
    the cost of a small kernel call).  The caller must then pass exactly those types (dtype, number
    of dimensions, C-contiguous layout).  ``fn`` is compiled (or loaded from numba's cache) for them,
    not run: the examples are left untouched.  Without numba, ``fn`` itself.
    """
    if not HAVE_NUMBA or not hasattr(fn, "overloads"):
        return fn
    sig = tuple(numba.typeof(a) for a in example_args)
    if sig not in fn.overloads:
        fn.compile(sig)
    return fn.overloads[sig].entry_point
