"""A nominal model that remembers its plan terms: every controller of a trajectory shares ``M, C, G``.

Every controller's :meth:`~idmp.control.Controller.prepare` evaluates the nominal ``M^, C^, G^`` along
the same ``(q_d, q_d')`` (PD for ``G^`` alone); on pybullet that is ~10 inverse-dynamics calls per
sample, more than a controlled run of the plan costs.  The terms depend on the plan only, so they are
kept per plan (the most recent :data:`PLANS_KEPT`) and returned as copies for an identical plan; terms
computed in another process can be handed in (:meth:`PlanTermsCache.add`), which is how the
``simulate`` stage computes each plan's terms once for all its worker processes.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict

import numpy as np

#: Plans whose terms are kept (a few hundred kB each).
PLANS_KEPT = 256

Terms = tuple[np.ndarray, np.ndarray, np.ndarray]


def plan_key(q: np.ndarray, qd: np.ndarray) -> bytes:
    """The identity of a plan: its bytes and shapes (the same plan -> the same terms, bit for bit)."""
    q, qd = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qd, dtype=float)
    return hashlib.sha1(q.tobytes() + qd.tobytes() + repr((q.shape, qd.shape)).encode()).digest()


class PlanTermsCache:
    """Wraps a :class:`~idmp.control.DynamicsModel`; ``terms`` of a known plan are reused bit for bit."""

    def __init__(self, model) -> None:
        self.model = model
        self._terms: OrderedDict[bytes, Terms] = OrderedDict()

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return self.model.inverse_dynamics(q, qd, qdd)

    def terms(self, q: np.ndarray, qd: np.ndarray) -> Terms:
        key = plan_key(q, qd)
        if key not in self._terms:
            q, qd = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qd, dtype=float)
            self.add(key, self.model.terms(q, qd))
        self._terms.move_to_end(key)
        return tuple(a.copy() for a in self._terms[key])  # type: ignore[return-value]

    def add(self, key: bytes, terms: Terms) -> None:
        """Remember the terms of the plan ``key`` (:func:`plan_key`), computed here or elsewhere."""
        self._terms[key] = terms
        while len(self._terms) > PLANS_KEPT:
            self._terms.popitem(last=False)

    def close(self) -> None:
        self.model.close()
