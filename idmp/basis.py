"""Gaussian kernels of the forcing term and their normalised features, eq. (2).

Kernels live in phase space. "Evenly spaced in time" means centres at
:math:`c_i = s(t_i)` for evenly spaced :math:`t_i \\in [0, \\tau]`, which is denser near the
goal in phase, as the phase decays exponentially.
"""

from __future__ import annotations

import enum

import numpy as np

TINY = 1e-300  # keeps sum(phi) > 0 where every kernel has underflowed


class Placement(enum.StrEnum):
    """Where the kernels go: evenly spaced in time, or at random.

    The placements of :func:`kernel_centres` and :func:`random_kernels`.
    """

    time = "time"
    random = "random"


def kernel_centres(n_kernels: int, o: float) -> np.ndarray:
    """Centres evenly spaced in time over the movement, mapped to phase: ``exp(-o * linspace(0, 1, n))``."""
    return np.exp(-o * np.linspace(0.0, 1.0, n_kernels))


def kernel_widths(centres: np.ndarray, overlap: float) -> np.ndarray:
    """Widths such that neighbouring kernels cross at height ``overlap``.

    .. math::

        \\varphi_i(c_{i+1}) = \\text{overlap}
        \\Rightarrow h_i = -\\ln(\\text{overlap}) / (c_{i+1} - c_i)^2

    The last kernel takes the width of its neighbour. A single kernel gets ``h = -ln(overlap)``
    (unit spacing), i.e. a broad kernel over the whole phase range.
    """
    if centres.size == 1:
        return np.array([-np.log(overlap)])
    spacing = np.abs(np.diff(centres))
    spacing = np.append(spacing, spacing[-1])
    return -np.log(overlap) / spacing**2


def random_kernels(
    n_kernels: int, o: float, overlap: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Random centres and widths, as the paper's experiment 1 uses.

    Centres are drawn uniformly in time over the movement (then mapped to phase); widths are the
    overlap rule of :func:`kernel_widths` on the sorted centres, each multiplied by a log-uniform
    factor in [1/2, 2], so kernels are neither degenerate nor all alike.
    """
    times = np.sort(rng.uniform(0.0, 1.0, n_kernels))
    centres = np.exp(-o * times)
    if n_kernels == 1:
        return centres, kernel_widths(centres, overlap)
    spacing = np.maximum(np.abs(np.diff(centres)), 1e-3 * np.ptp(centres) + 1e-12)
    widths = -np.log(overlap) / np.append(spacing, spacing[-1]) ** 2
    return centres, widths * np.exp(rng.uniform(np.log(0.5), np.log(2.0), n_kernels))


def kernel_activations(s: np.ndarray, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Raw Gaussian kernels :math:`\\varphi_i(s) = \\exp(-h_i (s - c_i)^2)`, eq. (2).

    Returns
    -------
    Phi : ndarray, shape (T, n)
    """
    return np.exp(-widths * (np.asarray(s, dtype=float)[:, None] - centres) ** 2)


def normalized_features(phi: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Normalised features of eq. (2): :math:`\\psi_i = \\varphi_i(s)\\, s / \\sum_i \\varphi_i(s)`.

    They sum to ``s`` (eq. 7), which is what makes the forcing term vanish at the goal.
    """
    return phi * (np.asarray(s, dtype=float) / np.maximum(phi.sum(axis=1), TINY))[:, None]
