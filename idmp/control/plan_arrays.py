"""The per-plan arrays of the NN law's compiled step: everything it reads that depends on the plan only.

:func:`pack_plan_terms` lays the plan and the nominal model's terms along it out as one row per step;
:func:`active_features` keeps, per step, only the centres whose feature reaches ``s_min`` (the law
then touches a few weights per step, not all of them).
"""

from __future__ import annotations

import numpy as np

from idmp.control._jit import HAVE_NUMBA, maybe_njit


def pack_plan_terms(
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    M: np.ndarray,
    C: np.ndarray,
    G: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    """One row per step: ``[q_d, q_d', q_d'', vec M^, vec C^, G^, lower, upper]``, (T, 6n + 2n^2).

    A single contiguous array keeps the compiled step's argument list short (numba's per-argument
    dispatch cost dominates a 3-joint step otherwise).
    """
    T = len(q)
    return np.ascontiguousarray(
        np.hstack([q, qd, qdd, M.reshape(T, -1), C.reshape(T, -1), G, lower, upper]), dtype=float
    )


def _gather_active(S: np.ndarray, s_min: float, idx: np.ndarray, val: np.ndarray) -> None:
    """Each row's entries ``S >= s_min``, in column order, into the front of that row of ``idx, val``."""
    T, N = S.shape
    for k in range(T):
        m = 0
        for j in range(N):
            if S[k, j] >= s_min:
                idx[k, m] = j
                val[k, m] = S[k, j]
                m += 1


_gather_active_compiled = maybe_njit(_gather_active) if HAVE_NUMBA else None


def active_features(S: np.ndarray, s_min: float) -> tuple[np.ndarray, np.ndarray]:
    """Sparse form of the plan's features: per step the indices and values with ``S >= s_min``.

    Returns ``idx`` (T, K) int64 and ``val`` (T, K); rows are padded with index ``N`` (a scratch row
    of the weight store) and value 0, so padding never aliases a real centre.
    """
    S = np.ascontiguousarray(S, dtype=float)
    T, N = S.shape
    mask = S >= s_min
    count = mask.sum(axis=1)
    K = max(int(count.max(initial=0)), 1)
    idx = np.full((T, K), N, dtype=np.int64)
    val = np.zeros((T, K))
    if _gather_active_compiled is not None:  # one pass; a lattice's (T, N) is millions of entries
        _gather_active_compiled(S, float(s_min), idx, val)
        return idx, val
    rows, cols = np.nonzero(mask)  # row-major: each row's active centres in increasing order
    slot = np.arange(len(rows)) - np.repeat(np.cumsum(count) - count, count)
    idx[rows, slot], val[rows, slot] = cols, S[rows, cols]
    return idx, val
