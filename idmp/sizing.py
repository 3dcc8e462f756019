r"""A model's size from its demonstration: the kernel count, the gains that go with it, the growth cap.

The paper's settings (20 kernels, :math:`K = 156.25`, :math:`D = 25`) suit a LASA letter of a second or
two.  A hand-made demonstration of 20 s with a dozen strokes has ten times the content, and the same
20 kernels round every corner off.  These rules size a model from its demonstration instead:

**Kernels.** :func:`fewest_kernels`: the fewest kernels on the ladder :math:`20, 25, 31, 39, \ldots`
(:math:`n_{k+1} = \operatorname{round}(1.25\, n_k)`) whose DMP reproduces the demonstration within an
RMS deviation, up to :func:`kernels_for` the duration at :data:`MAX_KERNELS_PER_SECOND`.  A count per
second alone cannot serve: the content of a second differs.  At 5 kernels per second WPI's real Touch
recording (21.5 s) is fitted to 0.42 mm RMS, but 20 s of quicker strokes (peaks of 0.28 m/s, corners at
2 m/s^2) only to 1.6 mm; the ladder gives them 119 and 232 kernels for 0.4 mm.  Finer detail is what
IDMP's increments add, where the fit misses it.

**Gains.** The transformation system (1) filters the forcing term with the spring
:math:`K/\tau^2`: its bandwidth is :math:`\sqrt{K}` per movement, 12.5 rad with the default :math:`K`,
two oscillations.  With a forcing term of :math:`n` kernels that spring is far slower than the detail
the kernels carry, and the position error of a rollout is the forcing term's fit error -- and the
noise of the demonstrated acceleration it is fitted to -- *integrated* over the movement: it drifts.
:func:`gains_for` keeps the ratio of the two fixed,

.. math:: K = K_{20} \left(\frac{\max(n, 20)}{20}\right)^2, \qquad D = 2\sqrt{K},

which is the paper's :math:`K_{20} = 156.25, D = 25` at 20 kernels, and critically damped at any
:math:`n`.  On 20 s of strokes with a sensor's 0.02 mm noise (``tests/idmp/test_sizing.py``) it takes
a 100-kernel DMP from 0.89 to 0.24 mm RMS; on a 21.5 s recording of a real Touch (108 kernels) IDMP
then reaches 0.25 mm in 61 increments, against 0.40 mm after 108 with the paper's gains
(``docs/own-skills.md``).

**Growth cap.** :func:`increments_for`: a quarter as many increments as the base DMP has kernels
(:math:`M \le \lceil n/4 \rceil`).  On a base that already meets its tolerance the increments refine
it slowly (on 20 s of strokes, 0.340 to 0.332 mm over the first 58 of 232) at a cost that grows with
each (0.3 s an increment on 45 s of strokes), so a larger cap buys little for its time.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from .errors import ParameterError
from .validation import check_demos

if TYPE_CHECKING:
    from .dmp import DMP

__all__ = [
    "AUTO",
    "LADDER_STEP",
    "MAX_KERNELS_PER_SECOND",
    "MIN_KERNELS",
    "fewest_kernels",
    "gains_for",
    "increments_for",
    "kernel_ladder",
    "kernels_for",
]

#: The value of a size parameter that asks for these rules.
AUTO = "auto"
#: The most kernels per second of demonstration :func:`fewest_kernels` tries (kernels 50 ms apart).
MAX_KERNELS_PER_SECOND = 20.0
#: The fewest kernels: the paper's count, which suits a letter of 1-4 s.
MIN_KERNELS = 20
#: The ratio of neighbouring counts on :func:`kernel_ladder`.
LADDER_STEP = 1.25
#: The paper's stiffness at :data:`MIN_KERNELS` kernels.
K_AT_MIN = 156.25


def kernels_for(
    duration: float, per_second: float = MAX_KERNELS_PER_SECOND, minimum: int = MIN_KERNELS
) -> int:
    """Kernel count for a demonstration of ``duration`` seconds.

    .. math:: n = \\max(n_{min}, \\lceil r \\, T \\rceil)

    Parameters
    ----------
    duration : float
        :math:`T`, seconds (> 0).
    per_second : float
        :math:`r`, kernels per second (> 0).
    minimum : int
        :math:`n_{min}` (>= 1).

    Returns
    -------
    int
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError(f"duration must be a finite number > 0 s, got {duration!r}")
    if not (math.isfinite(per_second) and per_second > 0):
        raise ParameterError(f"per_second must be a finite number > 0, got {per_second!r}")
    if int(minimum) < 1:
        raise ParameterError(f"minimum must be an integer >= 1, got {minimum!r}")
    # round() first: 5 * 4.0 must not become 21 by a last-bit excess
    return max(int(minimum), math.ceil(round(per_second * duration, 9)))


def kernel_ladder(maximum: int, minimum: int = MIN_KERNELS, step: float = LADDER_STEP) -> list[int]:
    """The kernel counts :func:`fewest_kernels` tries, from ``minimum`` up to and including ``maximum``.

    Each is ``round(step n)`` of the one before, ``n``, and at least one more.
    """
    if int(minimum) < 1 or int(maximum) < int(minimum):
        raise ParameterError(f"the ladder needs 1 <= minimum <= maximum, got {minimum!r} and {maximum!r}")
    if not step > 1:
        raise ParameterError(f"step must be a number > 1, got {step!r}")
    counts = [int(minimum)]
    while counts[-1] < maximum:
        counts.append(min(int(maximum), max(counts[-1] + 1, round(step * counts[-1]))))
    return counts


def fewest_kernels(
    build: Callable[[int], DMP],
    t,
    x,
    xd=None,
    xdd=None,
    *,
    tol: float,
    maximum: int,
    minimum: int = MIN_KERNELS,
) -> DMP:
    """The DMP of the fewest kernels on :func:`kernel_ladder` within ``tol`` RMS of the demonstration(s).

    .. math:: n^* = \\min \\{ n \\in \\text{ladder} :
        \\sqrt{\\tfrac{1}{T} \\textstyle\\sum_t \\|x^n(t) - x(t)\\|^2} \\le \\text{tol} \\}

    with :math:`x^n` the rollout of the DMP of :math:`n` kernels fitted to the demonstration, towards
    its start, goal and duration (over several demonstrations, all their samples together).

    Parameters
    ----------
    build : callable
        ``build(n)``: an unfitted :class:`~idmp.DMP` of ``n`` kernels (its gains, e.g. :func:`gains_for`,
        are the caller's).
    t, x, xd, xdd : array_like, or lists of them
        The demonstration(s), as :meth:`idmp.DMP.fit` takes them.
    tol : float
        RMS deviation, in the demonstration's units (> 0).
    maximum, minimum : int
        The ladder's ends; the DMP of ``maximum`` kernels is returned when none reaches ``tol``.

    Returns
    -------
    DMP
        Fitted.
    """
    if not (np.isfinite(tol) and tol > 0):
        raise ParameterError(f"tol must be a finite number > 0, got {tol!r}")
    demos = check_demos(t, x, xd, xdd)
    for n in kernel_ladder(maximum, minimum):
        dmp = build(n).fit(t, x, xd, xdd)
        squared = [
            np.sum((dmp.rollout(d.t, x0=d.x[0], g=d.x[-1], tau=d.t[-1] - d.t[0]) - d.x) ** 2, axis=1)
            for d in demos
        ]
        if np.sqrt(np.mean(np.concatenate(squared))) <= tol:
            break
    return dmp


def gains_for(n_kernels: int) -> tuple[float, float]:
    """Stiffness and damping of eq. (1) for a forcing term of ``n_kernels`` kernels.

    .. math:: K = 156.25 \\left(\\frac{\\max(n, 20)}{20}\\right)^2, \\qquad D = 2\\sqrt{K}

    Returns
    -------
    K, D : float
        The paper's (156.25, 25.0) for up to 20 kernels.
    """
    n = int(n_kernels)
    if n < 1:
        raise ParameterError(f"n_kernels must be an integer >= 1, got {n_kernels!r}")
    m = max(n, MIN_KERNELS)
    K = K_AT_MIN * m * m / MIN_KERNELS**2  # integers first: 108 kernels give 4556.25, not 4556.250000000001
    return K, 2.0 * math.sqrt(K)


def increments_for(n_kernels: int) -> int:
    """Growth cap of an IDMP on a base DMP of ``n_kernels`` kernels: :math:`\\lceil n / 4 \rceil`."""
    n = int(n_kernels)
    if n < 1:
        raise ParameterError(f"n_kernels must be an integer >= 1, got {n_kernels!r}")
    return -(-n // 4)
