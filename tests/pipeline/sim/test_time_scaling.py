"""A plan's torque demand and its time scaling (pipeline.sim.time_scaling): the stretch is the smallest
that fits the budget, checked against an independent slowed-down evaluation of the dynamics."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from pipeline.sim.time_scaling import stretched_times, torque_demand


def _dynamics(seed: int = 0, T: int = 400, n: int = 3):
    """A plan with a configuration-dependent SPD M, a C linear in the velocity (as Coriolis is) and G."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0, T)
    q = np.column_stack([0.3 * np.sin(2 * np.pi * (k + 1) * 0.7 * t) for k in range(n)])
    qd = np.gradient(q, t, axis=0)
    qdd = np.gradient(qd, t, axis=0)
    A = rng.normal(size=(n, n))
    M = np.stack([A @ A.T + np.eye(n) * (1 + 0.2 * np.sin(qi[0])) for qi in q]) * 0.01
    Gamma = rng.normal(size=(n, n, n)) * 0.005

    def C(qd_):
        return np.einsum("ijk,tk->tij", Gamma, qd_)

    G = 0.05 * np.cos(q)
    return t, M, C, G, qd, qdd


def _peak_when_slowed(M, C, G, qd, qdd, r: float) -> float:
    """|tau| of the plan executed r times slower, evaluated from scratch: q' / r, q'' / r^2."""
    v, a = qd / r, qdd / r**2
    tau = np.einsum("tij,tj->ti", M, a) + np.einsum("tij,tj->ti", C(v), v) + G
    return float(np.abs(tau).max())


def test_the_stretch_is_the_smallest_that_keeps_the_torque_within_the_budget() -> None:
    t, M, C, G, qd, qdd = _dynamics()
    peak = _peak_when_slowed(M, C, G, qd, qdd, 1.0)
    budget = 0.6 * peak
    d = torque_demand(t, M, C(qd), G, qd, qdd, budget)
    assert_allclose(d.peak, peak, rtol=1e-12)
    assert not d.within and d.scale > 1
    assert _peak_when_slowed(M, C, G, qd, qdd, d.scale) <= budget * (1 + 1e-12)
    assert _peak_when_slowed(M, C, G, qd, qdd, d.scale * (1 - 1e-4)) > budget
    # where the peak is: the sample and joint of the largest |tau|
    tau = np.einsum("tij,tj->ti", M, qdd) + np.einsum("tij,tj->ti", C(qd), qd) + G
    k, j = np.unravel_index(np.argmax(np.abs(tau)), tau.shape)
    assert (d.joint, d.time) == (j, t[k] - t[0])


def test_a_plan_within_the_budget_is_not_slowed_and_gravity_beyond_it_cannot_be() -> None:
    t, M, C, G, qd, qdd = _dynamics(seed=1)
    peak = _peak_when_slowed(M, C, G, qd, qdd, 1.0)
    within = torque_demand(t, M, C(qd), G, qd, qdd, 1.01 * peak)
    assert within.within and within.scale == 1.0
    hopeless = torque_demand(t, M, C(qd), G, qd, qdd, 0.5 * float(np.abs(G).max()))
    assert not hopeless.within and hopeless.scale == np.inf


def test_stretched_times_keep_the_start() -> None:
    t = np.array([2.0, 2.5, 3.0])
    assert_allclose(stretched_times(t, 2.0), [2.0, 3.0, 4.0])
    assert stretched_times(t, 1.0) is t
