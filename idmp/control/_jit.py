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


def maybe_njit(fn: F) -> F:
    """``numba.njit(cache=True)(fn)`` when numba is available, else ``fn`` itself."""
    if HAVE_NUMBA:
        return numba.njit(cache=True)(fn)
    return fn


def specialised(fn: Callable, *example_args) -> Callable:
    """The compiled entry point of ``fn`` for the argument types of ``example_args``.

    Calling it skips numba's dispatcher (type inference of every argument on every call, about half
    the cost of a small kernel call).  The caller must then pass exactly those types (dtype, number
    of dimensions, C-contiguous layout).  Without numba, ``fn`` itself.
    """
    if not HAVE_NUMBA or not hasattr(fn, "overloads"):
        return fn
    fn(*example_args)  # compile for these types if not done yet
    sig = tuple(numba.typeof(a) for a in example_args)
    return fn.overloads[sig].entry_point
