r"""Gaussian RBF network ``S(z)`` with an incremental centre set (Section 4.2).

The network output is :math:`\hat W^T S(z)` with

.. math::

    S_j(z) = \exp\Big(-\tfrac12 \big\| (z - c_j) \oslash \sigma \big\|^2\Big),

:math:`\sigma` one width per input dimension.  The paper's incremental network extends the feature
vector when the task changes and keeps what was learned, :math:`\hat W = [\hat W_{ori} \,|\, \hat W_{ex}]`
(the expression used in (48)).  Here the extension is geometric: a new trajectory's inputs are scanned
and a centre is added wherever a sample lies farther than ``add_radius`` (in widths) from every
existing centre, i.e. only where the new trajectory leaves the region the network already covers.
Old centres and their weights are never moved; new weights start at zero.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from idmp.errors import ParameterError

#: Samples per block when distances to every centre are formed at once.
_BLOCK = 256


def _blocks(z: np.ndarray) -> list[np.ndarray]:
    return [z[i : i + _BLOCK] for i in range(0, len(z), _BLOCK)] or [z]


class IncrementalRBF:
    """An RBF network whose centre set only grows.

    Parameters
    ----------
    widths : array (d,)
        Gaussian width per input dimension (same units as ``z``).
    n_out : int
        Output dimension (joints).
    add_radius : float
        A sample farther than this many widths (normalised Euclidean distance) from all centres gets a
        new centre. Default 1.0: neighbouring Gaussians then overlap at ``exp(-1/2) ~ 0.6``.
    centres : array (N, d), optional
        Initial centres (e.g. from a previous skill).
    weights : array (N, n_out), optional
        Initial weights matching ``centres``; zeros if omitted.

    Attributes
    ----------
    centres : ndarray (N, d)
    weights : ndarray (N, n_out)
        ``W`` of the paper, one row per centre, so ``W^T S(z)`` is ``weights.T @ S``.
    n_original : int
        Number of centres before the most recent :meth:`extend` (the ``W_ori`` block).
    """

    def __init__(
        self,
        widths: ArrayLike,
        n_out: int,
        add_radius: float = 1.0,
        centres: ArrayLike | None = None,
        weights: ArrayLike | None = None,
    ) -> None:
        self.widths = np.asarray(widths, dtype=float)
        if self.widths.ndim != 1 or np.any(self.widths <= 0):
            raise ParameterError(
                f"widths must be a positive vector, one per input dimension, got {self.widths.tolist()!r}"
            )
        self.n_out = int(n_out)
        self.add_radius = float(add_radius)
        d = self.widths.size
        self.centres = np.empty((0, d)) if centres is None else np.array(centres, dtype=float).reshape(-1, d)
        if weights is None:
            self.weights = np.zeros((len(self.centres), self.n_out))
        else:
            self.weights = np.array(weights, dtype=float).reshape(len(self.centres), self.n_out)
        self.n_original = len(self.centres)

    @property
    def n_centres(self) -> int:
        """Number of centres ``N``."""
        return len(self.centres)

    def features(self, z: ArrayLike) -> np.ndarray:
        """``S(z)``: (..., d) -> (..., N)."""
        z = np.asarray(z, dtype=float) / self.widths
        c = self.centres / self.widths
        # |z - c|^2 expanded, so a (T, N) plan needs (T, N) memory, not (T, N, d): |z|^2 - 2 z.c + |c|^2,
        # then exp(-d2 / 2), each step in place in the one (T, N) array
        s = (2.0 * z) @ c.T
        np.subtract((z**2).sum(-1)[..., None], s, out=s)
        s += (c**2).sum(-1)
        np.maximum(s, 0.0, out=s)
        s *= -0.5
        return np.exp(s, out=s)

    def __call__(self, z: ArrayLike) -> np.ndarray:
        """Network output ``W^T S(z)``: (..., d) -> (..., n_out)."""
        return self.features(z) @ self.weights

    def distance_to_centres(self, z: ArrayLike) -> np.ndarray:
        """Normalised distance from each sample (T, d) to its nearest centre, (T,); inf if none."""
        z = np.atleast_2d(np.asarray(z, dtype=float))
        if self.n_centres == 0:
            return np.full(len(z), np.inf)
        u = (z[:, None, :] - self.centres[None]) / self.widths
        return np.sqrt(np.min(np.einsum("tnd,tnd->tn", u, u), axis=1))

    def extend(self, z: ArrayLike) -> int:
        """Add centres where the trajectory ``z`` (T, d) leaves the covered region.

        Greedy in trajectory order: a sample farther than ``add_radius`` from every centre (old ones
        and those added so far) becomes a centre with zero weight.  Existing centres and weights are
        kept bit for bit.

        Returns
        -------
        int
            Number of centres added.
        """
        z = np.atleast_2d(np.asarray(z, dtype=float)) / self.widths
        self.n_original = self.n_centres
        r2 = self.add_radius**2
        # Only samples uncovered by the old centres can become new centres; the greedy pass then
        # needs distances to the few new ones only.
        if self.n_centres:
            old = self.centres / self.widths
            # in blocks of samples, so the (block, N, d) differences stay small
            d2_old = np.concatenate(
                [np.min(((b[:, None, :] - old[None]) ** 2).sum(-1), axis=1) for b in _blocks(z)]
            )
            candidates = z[d2_old > r2]
        else:
            candidates = z
        # The greedy pass, one step per centre added rather than per sample: a new centre marks the
        # later candidates it covers, and the next centre is the first candidate left unmarked.
        covered = np.zeros(len(candidates), dtype=bool)
        chosen: list[int] = []
        i = 0
        while i < len(candidates):
            i += int(np.argmin(covered[i:]))  # the first False from i on, or i itself if none
            if covered[i]:
                break
            chosen.append(i)
            covered[i + 1 :] |= ((candidates[i + 1 :] - candidates[i]) ** 2).sum(-1) <= r2
            i += 1
        m = len(chosen)
        if m:
            self.centres = np.vstack([self.centres, candidates[chosen] * self.widths])
            self.weights = np.vstack([self.weights, np.zeros((m, self.n_out))])
        return m

    def state(self) -> dict[str, np.ndarray]:
        """Arrays that define the network (for saving it as a stage artifact, e.g. ``np.savez``)."""
        return {
            "widths": self.widths.copy(),
            "centres": self.centres.copy(),
            "weights": self.weights.copy(),
            "add_radius": np.array(self.add_radius),
            "n_original": np.array(self.n_original),
        }

    @classmethod
    def from_state(cls, state: dict[str, np.ndarray]) -> IncrementalRBF:
        """Inverse of :meth:`state`."""
        net = cls(
            state["widths"],
            np.shape(state["weights"])[1],
            float(state["add_radius"]),
            state["centres"],
            state["weights"],
        )
        net.n_original = int(state["n_original"])
        return net

    def copy(self) -> IncrementalRBF:
        """An independent copy (centres, weights, widths)."""
        out = IncrementalRBF(self.widths, self.n_out, self.add_radius, self.centres, self.weights)
        out.n_original = self.n_original
        return out
