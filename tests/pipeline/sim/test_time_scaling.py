"""A plan's torque demand and its time scaling (pipeline.sim.time_scaling), alone and in the ``simulate``
stage: the stretch is the smallest that fits the budget, checked against an independent slowed-down
evaluation of the dynamics; a too-fast plan is refused before any simulation, saying by how much."""

from __future__ import annotations

import dataclasses
import types

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.config import ControllerConfig, SimConfig
from pipeline.sim.time_scaling import stretched_times, torque_demand
from pipeline.stages import simulate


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


def _fast_circle() -> simulate.Trajectory:
    """A 30 mm circle twice a second, 2 cm above the plane, in the arm's workspace: a fast hand."""
    t = np.linspace(0.0, 2.0, 2001)
    w = 2 * np.pi * 2.0
    x = np.column_stack([0.03 * np.sin(w * t), 0.03 * (1 - np.cos(w * t)), np.full_like(t, 0.02)])
    return simulate.Trajectory("circle", "circle", t, x, x[-1].copy(), None)


def _ctx(**sim: object) -> types.SimpleNamespace:
    return types.SimpleNamespace(
        cfg=types.SimpleNamespace(sim=SimConfig(**sim), controller=ControllerConfig())
    )


@pytest.fixture(scope="module")
def circle_peak() -> float:
    return simulate.fit_plan(_ctx(), _fast_circle()).demand.peak


def test_the_stage_slows_a_too_fast_plan_on_the_arm_just_enough(circle_peak: float) -> None:
    tau_max = circle_peak  # the budget (0.8 tau_max) is 80 % of what the plan asks
    fp = simulate.fit_plan(_ctx(tau_max=tau_max, time_scaling=True), _fast_circle())
    assert fp.scale > 1 and fp.scale == np.ceil(fp.scale * 100) / 100  # rounded up to 1 %
    assert fp.demand.within and fp.demand.peak <= 0.8 * tau_max
    assert_allclose(fp.traj.t[-1], 2.0 * fp.scale)
    assert_allclose(fp.traj.x, _fast_circle().x)  # the same path, slower
    # just enough: 2 % less stretch would not fit
    less = dataclasses.replace(_fast_circle(), t=stretched_times(_fast_circle().t, fp.scale - 0.02))
    assert not simulate.fit_plan(_ctx(tau_max=tau_max), less).demand.within
    simulate.check_torques([fp], SimConfig(tau_max=tau_max, time_scaling=True))  # nothing to refuse


def test_a_too_fast_plan_is_refused_saying_by_how_much(circle_peak: float) -> None:
    sim = SimConfig(tau_max=circle_peak)
    fp = simulate.fit_plan(_ctx(tau_max=circle_peak), _fast_circle())
    assert fp.scale == 1.0 and not fp.demand.within
    with pytest.raises(simulate.TooFastError) as info:
        simulate.check_torques([fp], sim)
    message = str(info.value)
    assert message.startswith(f"simulate: case 'circle': the plan needs {circle_peak:.3g} N m at joint ")
    assert f"0.8 x {circle_peak:g} = {0.8 * circle_peak:.3g} N m" in message
    assert "times too fast (its 2.00 s would need" in message and "sim.time_scaling=true" in message


def test_a_pen_bound_fits_the_envelope_to_the_plan_and_none_keeps_the_configured_one() -> None:
    from pipeline.sim.phantom_kinematics import jacobian

    fixed = simulate.fit_plan(_ctx(), _fast_circle())
    assert fixed.controller == ControllerConfig()
    ctx = _ctx()
    ctx.cfg.controller = ControllerConfig(pen_bound=3e-3)
    fp = simulate.fit_plan(ctx, _fast_circle())
    env = fp.controller.envelope
    b = env.vinf * np.asarray(env.k2)  # each joint's final bound
    cp = simulate._commanded(ctx, fp.traj)
    J = jacobian(cp.q, simulate._geometry())
    # inside the final envelope the pen is within 3 mm at every sample of the plan, for any signs
    worst = np.abs(J) @ b  # per axis, the largest |J e| component when each |e_i| <= b_i
    assert (np.linalg.norm(worst, axis=1) <= 3e-3 * (1 + 1e-9)).all()
    assert np.linalg.norm(worst, axis=1).max() > 0.5 * 3e-3 / np.sqrt(3)  # and not far tighter than that
    assert fp.controller.nn.k_b >= ControllerConfig().nn.k_b
    assert fp.controller.nn.gamma > ControllerConfig().nn.gamma  # a quick circle: learnt faster


def test_the_pen_bound_is_a_distance_in_the_task_frame_whatever_the_placement_scale() -> None:
    from pipeline.config.schema import PlacementConfig

    def final_bounds(scale: float) -> np.ndarray:
        ctx = _ctx(placement=PlacementConfig(scale=scale))
        ctx.cfg.controller = ControllerConfig(pen_bound=3e-3)
        small = dataclasses.replace(_fast_circle(), x=_fast_circle().x / scale)  # the same path on the arm
        env = simulate.fit_plan(ctx, small).controller.envelope
        return env.vinf * np.asarray(env.k2)

    # a task drawn at half size (scale 2 on the arm): 3 mm in the task frame are 6 mm at the pen
    assert_allclose(final_bounds(2.0), 2 * final_bounds(1.0), rtol=1e-9)
