r"""Exact integration of the DMP's transformation system for a known forcing input.

Because the phase is known in closed form (eq. 3), the forcing term can be evaluated at every
sample before integration. What remains of eq. (1) is a linear time-invariant system per
dimension,

.. math:: \tau \dot v = u(t) - K x - D v, \qquad \tau \dot x = v,

with the known input :math:`u = K g + P(s) + S f(s)`. Holding ``u`` piecewise linear between
samples (first-order hold) makes the discretisation exact for that input, and the resulting
second-order recurrence (closed-form coefficients) is run by :func:`scipy.signal.lfilter` (compiled)
over all samples and dimensions at once, instead of a Python loop over time steps.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicHermiteSpline
from scipy.signal import lfilter

_UNIFORM_RTOL = 1e-6
_REFINE = 4  # a non-uniform grid is integrated on a uniform grid this many times finer


def _expm_2x2(A: np.ndarray, t: float) -> np.ndarray:
    r""":math:`e^{A t}` of a real 2x2 matrix in closed form (all damping regimes, critical included).

    .. math:: e^{A t} = e^{\mu t} \left[\cosh(q t) I + \frac{\sinh(q t)}{q} (A - \mu I)\right],
              \quad \mu = \tfrac{1}{2}\mathrm{tr} A, \; q = \sqrt{\mu^2 - \det A}
    """
    mu = 0.5 * np.trace(A)
    q = np.sqrt(complex(mu * mu - np.linalg.det(A)))
    qt = q * t
    sinhc = t if abs(qt) < 1e-8 else np.sinh(qt) / q  # sinh(qt)/q -> t as q -> 0 (critical damping)
    return (np.exp(mu * t) * (np.cosh(qt) * np.eye(2) + sinhc * (A - mu * np.eye(2)))).real


def _transfer_function(Phi: np.ndarray, B: np.ndarray, C: np.ndarray, feedthrough: float) -> np.ndarray:
    r"""Numerator of :math:`C (zI - \Phi)^{-1} B + d` over the denominator :math:`\det(zI - \Phi)`."""
    tr, det = np.trace(Phi), np.linalg.det(Phi)
    adj_const = np.array([[-Phi[1, 1], Phi[0, 1]], [Phi[1, 0], -Phi[0, 0]]])
    return np.array([feedthrough, C @ B - feedthrough * tr, C @ adj_const @ B + feedthrough * det])


@lru_cache(maxsize=256)  # pure function of four floats; rollouts on one grid (IDMP growth) reuse it
def _foh_filters(dt: float, tau: float, K: float, D: float):
    r"""Discrete filters (numerator for x, numerator for v, denominator, state maps) for step ``dt``.

    Returns ``(num_x, num_v, den, Phi, gamma2, Phi_inv)``; the arrays are shared between calls
    (cached), so callers must not modify them.

    First-order hold of the input ``u`` between samples, exact for the linear system:

    .. math::
        z_{k+1} = \Phi z_k + (\Gamma_1 - \Gamma_2) u_k + \Gamma_2 u_{k+1}, \quad
        \Phi = e^{A \Delta t}, \;
        \Gamma_1 = A^{-1} (\Phi - I) B, \;
        \Gamma_2 = \Gamma_1 - A^{-1} \Phi B + \tfrac{1}{\Delta t} A^{-2} (\Phi - I) B
    """
    A = np.array([[0.0, 1.0 / tau], [-K / tau, -D / tau]])
    B = np.array([0.0, 1.0 / tau])
    Phi = _expm_2x2(A, dt)
    A_inv = np.array([[-D * tau / K, -tau / K], [tau, 0.0]])  # inverse of A (K > 0)
    gamma1 = A_inv @ ((Phi - np.eye(2)) @ B)
    gamma2 = gamma1 - A_inv @ (Phi @ B) + A_inv @ (A_inv @ ((Phi - np.eye(2)) @ B)) / dt
    # With w_k = z_k - gamma2 u_k the recurrence is a standard state-space model
    # w_{k+1} = Phi w_k + Bw u_k, z_k = w_k + gamma2 u_k.
    Bw = Phi @ gamma2 + gamma1 - gamma2
    den = np.array([1.0, -np.trace(Phi), np.linalg.det(Phi)])
    num_x = _transfer_function(Phi, Bw, np.array([1.0, 0.0]), gamma2[0])
    num_v = _transfer_function(Phi, Bw, np.array([0.0, 1.0]), gamma2[1])
    # Phi^-1 steps the start state back to lfilter's initial conditions; it depends on the same four
    # floats, so it is inverted once here rather than in every rollout.
    return num_x, num_v, den, Phi, gamma2, np.linalg.inv(Phi)


def _initial_conditions(den: np.ndarray, y_past: np.ndarray) -> np.ndarray:
    """``lfilter`` state (transposed direct form II) reproducing outputs ``y[-1], y[-2]``.

    With zero past input.
    """
    a1, a2 = den[1] / den[0], den[2] / den[0]
    return np.stack([-a1 * y_past[0] - a2 * y_past[1], -a2 * y_past[0]])


def integrate_uniform(
    dt: float,
    u: np.ndarray,
    x0: np.ndarray,
    v0: np.ndarray,
    tau: float,
    K: float,
    D: float,
    *,
    velocity: bool = True,
) -> tuple[np.ndarray, np.ndarray | None]:
    r"""Integrate the transformation system on a uniform grid with exact first-order hold.

    Parameters
    ----------
    dt : float
        Sample spacing, seconds.
    u : ndarray, shape (T, d)
        Input :math:`K g + P(s) + S f(s)` at every sample.
    x0, v0 : ndarray, shape (d,)
        Initial position and scaled velocity :math:`v = \tau \dot x`.
    tau, K, D : float
        Temporal scaling, stiffness and damping of eq. (1).
    velocity : bool
        Also filter the velocity; without it ``v`` is ``None`` (a position-only rollout skips one
        of the two filter passes; ``x`` is the same either way).

    Returns
    -------
    x : ndarray, shape (T, d)
    v : ndarray, shape (T, d), or None
    """
    filters = _foh_filters(float(dt), float(tau), float(K), float(D))
    num_x, num_v, den = filters[:3]
    w_m1, w_m2 = _past_states(filters, u[0], x0, v0)
    x = lfilter(num_x, den, u, axis=0, zi=_initial_conditions(den, np.stack([w_m1[0], w_m2[0]])))[0]
    if not velocity:
        return x, None
    v = lfilter(num_v, den, u, axis=0, zi=_initial_conditions(den, np.stack([w_m1[1], w_m2[1]])))[0]
    return x, v


def _past_states(filters: tuple, u0: np.ndarray, x0: np.ndarray, v0: np.ndarray) -> tuple[np.ndarray, ...]:
    """States ``w`` one and two steps before the start under zero input, each (2, d).

    From them :func:`_initial_conditions` gives lfilter's initial state; ``filters`` from
    :func:`_foh_filters`.
    """
    gamma2, Phi_inv = filters[4], filters[5]
    w0 = np.stack([x0, v0]) - gamma2[:, None] * u0[None, :]
    w_m1 = Phi_inv @ w0
    return w_m1, Phi_inv @ w_m1


def integrate_uniform_positions(
    dt: float, inputs: list[np.ndarray], x0: np.ndarray, v0: np.ndarray, tau: float, K: float, D: float
) -> list[np.ndarray]:
    r"""Positions of :func:`integrate_uniform` for several inputs from the same start, in one filter pass.

    The columns of all inputs are filtered side by side by one :func:`scipy.signal.lfilter` call
    (it filters every column on its own), each from the initial state :func:`integrate_uniform`
    gives it, so every result equals ``integrate_uniform(dt, u, x0, v0, tau, K, D,
    velocity=False)[0]`` bit for bit; only the per-call overhead is shared.

    Parameters
    ----------
    dt, x0, v0, tau, K, D
        As for :func:`integrate_uniform`.
    inputs : list of ndarray, each (T, d)
        Inputs :math:`u` at every sample.

    Returns
    -------
    list of ndarray, each (T, d)
        Positions, one per input.
    """
    filters = _foh_filters(float(dt), float(tau), float(K), float(D))
    num_x, den = filters[0], filters[2]
    zi = []
    for u in inputs:
        w_m1, w_m2 = _past_states(filters, u[0], x0, v0)
        zi.append(_initial_conditions(den, np.stack([w_m1[0], w_m2[0]])))
    x = lfilter(num_x, den, np.concatenate(inputs, axis=1), axis=0, zi=np.concatenate(zi, axis=1))[0]
    d = x0.size
    return [x[:, i * d : (i + 1) * d] for i in range(len(inputs))]


def is_uniform(t: np.ndarray) -> bool:
    """Whether the samples of ``t`` are evenly spaced (relative tolerance 1e-6)."""
    steps = np.diff(t)
    return steps.size == 0 or bool(np.all(np.abs(steps - steps.mean()) <= _UNIFORM_RTOL * steps.mean()))


def input_grid(t: np.ndarray) -> tuple[np.ndarray, bool]:
    """The times at which :func:`integrate_on_grid` needs the input ``u``, and whether that is ``t``.

    A uniform ``t`` (starting at 0) is its own grid; a non-uniform one is integrated on a uniform
    grid :data:`_REFINE` times finer.
    """
    if is_uniform(t):
        return t, True
    return np.linspace(t[0], t[-1], _REFINE * (t.size - 1) + 1), False


def integrate_on_grid(
    t: np.ndarray,
    grid: np.ndarray,
    uniform: bool,
    u: np.ndarray,
    x0: np.ndarray,
    v0: np.ndarray,
    tau: float,
    K: float,
    D: float,
    *,
    velocity: bool = True,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Integrate over ``t`` given the input ``u`` on ``grid, uniform = input_grid(t)``.

    A non-uniform ``t`` is read back from the fine grid with a cubic Hermite spline through
    positions and velocities, which keeps the error at the level of the first-order hold itself.
    With ``velocity=False`` the returned ``v`` is ``None`` (and ``x`` unchanged).
    """
    if uniform:
        dt = t[1] - t[0] if t.size > 1 else 1.0
        return integrate_uniform(dt, u, x0, v0, tau, K, D, velocity=velocity)
    x, v = integrate_uniform(grid[1] - grid[0], u, x0, v0, tau, K, D)
    x_of_t = CubicHermiteSpline(grid, x, v / tau, axis=0)
    if not velocity:
        return x_of_t(t), None
    v_of_t = CubicHermiteSpline(grid, v, (u - K * x - D * v) / tau, axis=0)
    return x_of_t(t), v_of_t(t)


def integrate(
    t: np.ndarray, input_at, x0: np.ndarray, v0: np.ndarray, tau: float, K: float, D: float
) -> tuple[np.ndarray, np.ndarray]:
    """Integrate on any increasing grid ``t`` (starting at 0); ``input_at(t) -> (T, d)`` gives ``u``.

    A uniform grid is integrated directly. A non-uniform one is integrated on a uniform grid
    :data:`_REFINE` times finer and read back with a cubic Hermite spline through positions and
    velocities, which keeps the error at the level of the first-order hold itself.
    """
    grid, uniform = input_grid(t)
    return integrate_on_grid(t, grid, uniform, input_at(grid), x0, v0, tau, K, D)
