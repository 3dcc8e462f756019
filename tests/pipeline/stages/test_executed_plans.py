"""The plans of stage ``simulate`` as executed (pipeline.stages.simulate.executed_plans) on the real arm
model: a too-fast plan slowed just enough or refused before any simulation, saying by how much; an
envelope fitted to a pen bound, in the task frame."""

from __future__ import annotations

import dataclasses
import types

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.config import ControllerConfig, SimConfig
from pipeline.sim.time_scaling import stretched_times
from pipeline.stages.simulate import executed_plans as plans


def _fast_circle() -> plans.Trajectory:
    """A 30 mm circle twice a second, 2 cm above the plane, in the arm's workspace: a fast hand."""
    t = np.linspace(0.0, 2.0, 2001)
    w = 2 * np.pi * 2.0
    x = np.column_stack([0.03 * np.sin(w * t), 0.03 * (1 - np.cos(w * t)), np.full_like(t, 0.02)])
    return plans.Trajectory("circle", "circle", t, x, x[-1].copy(), None)


def _ctx(**sim: object) -> types.SimpleNamespace:
    return types.SimpleNamespace(
        cfg=types.SimpleNamespace(sim=SimConfig(**sim), controller=ControllerConfig())
    )


@pytest.fixture(scope="module")
def circle_peak() -> float:
    return plans.fit_plan(_ctx(), _fast_circle()).demand.peak


def test_the_stage_slows_a_too_fast_plan_on_the_arm_just_enough(circle_peak: float) -> None:
    tau_max = circle_peak  # the budget (0.8 tau_max) is 80 % of what the plan asks
    fp = plans.fit_plan(_ctx(tau_max=tau_max, time_scaling=True), _fast_circle())
    assert fp.scale > 1 and fp.scale == np.ceil(fp.scale * 100) / 100  # rounded up to 1 %
    assert fp.demand.within and fp.demand.peak <= 0.8 * tau_max
    assert_allclose(fp.traj.t[-1], 2.0 * fp.scale)
    assert_allclose(fp.traj.x, _fast_circle().x)  # the same path, slower
    # just enough: 2 % less stretch would not fit
    less = dataclasses.replace(_fast_circle(), t=stretched_times(_fast_circle().t, fp.scale - 0.02))
    assert not plans.fit_plan(_ctx(tau_max=tau_max), less).demand.within
    plans.check_torques([fp], SimConfig(tau_max=tau_max, time_scaling=True))  # nothing to refuse


def test_a_too_fast_plan_is_refused_saying_by_how_much(circle_peak: float) -> None:
    sim = SimConfig(tau_max=circle_peak)
    fp = plans.fit_plan(_ctx(tau_max=circle_peak), _fast_circle())
    assert fp.scale == 1.0 and not fp.demand.within
    with pytest.raises(plans.TooFastError) as info:
        plans.check_torques([fp], sim)
    message = str(info.value)
    assert message.startswith(f"simulate: case 'circle': the plan needs {circle_peak:.3g} N m at joint ")
    assert f"0.8 x {circle_peak:g} = {0.8 * circle_peak:.3g} N m" in message
    assert "times too fast (its 2.00 s would need" in message and "sim.time_scaling=true" in message


def test_a_pen_bound_fits_the_envelope_to_the_plan_and_none_keeps_the_configured_one() -> None:
    from pipeline.sim.phantom_kinematics import jacobian

    fixed = plans.fit_plan(_ctx(), _fast_circle())
    assert fixed.controller == ControllerConfig()
    ctx = _ctx()
    ctx.cfg.controller = ControllerConfig(pen_bound=3e-3)
    fp = plans.fit_plan(ctx, _fast_circle())
    env = fp.controller.envelope
    b = env.vinf * np.asarray(env.k2)  # each joint's final bound
    cp = plans.commanded(ctx, fp.traj)
    J = jacobian(cp.q, plans.geometry())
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
        env = plans.fit_plan(ctx, small).controller.envelope
        return env.vinf * np.asarray(env.k2)

    # a task drawn at half size (scale 2 on the arm): 3 mm in the task frame are 6 mm at the pen
    assert_allclose(final_bounds(2.0), 2 * final_bounds(1.0), rtol=1e-9)
