r"""A model's size from its demonstration: the kernel count, the gains that go with it, the growth cap.

The paper's settings (20 kernels, :math:`K = 156.25`, :math:`D = 25`) suit a LASA letter of a second or
two.  A hand-made demonstration of 20 s with a dozen strokes has ten times the content, and the same
20 kernels round every corner off.  These rules size a model from its demonstration instead:

**Kernels.** :math:`n = \max(n_{min}, \lceil r \, T \rceil)` for a demonstration of :math:`T` seconds
(:func:`kernels_for`), :math:`r = 5` kernels per second and :math:`n_{min} = 20`: neighbouring kernels
are 0.2 s apart, so a stroke of a hand (0.3-1 s) is covered by two to five of them, and a 1-4 s letter
keeps the paper's 20.  Finer detail is what IDMP's increments add, where the fit misses it.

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

**Growth cap.** :func:`increments_for`: as many increments as the base DMP has kernels, so the grown
skill holds at most three times the base's weights (:math:`2n + M`, with :math:`M \le n`).
"""

from __future__ import annotations

import math

from .errors import ParameterError

__all__ = ["AUTO", "KERNELS_PER_SECOND", "MIN_KERNELS", "gains_for", "increments_for", "kernels_for"]

#: The value of a size parameter that asks for these rules.
AUTO = "auto"
#: Kernels per second of demonstration (:func:`kernels_for`).
KERNELS_PER_SECOND = 5.0
#: The fewest kernels :func:`kernels_for` gives: the paper's count, which suits a letter of 1-4 s.
MIN_KERNELS = 20
#: The paper's stiffness at :data:`MIN_KERNELS` kernels.
K_AT_MIN = 156.25


def kernels_for(duration: float, per_second: float = KERNELS_PER_SECOND, minimum: int = MIN_KERNELS) -> int:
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
    """Growth cap of an IDMP on a base DMP of ``n_kernels`` kernels: ``n_kernels`` increments."""
    n = int(n_kernels)
    if n < 1:
        raise ParameterError(f"n_kernels must be an integer >= 1, got {n_kernels!r}")
    return n
