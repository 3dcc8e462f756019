"""The writing plane's press (pipeline.sim.scenes.WritingPlane.command): a step at the plane, or faded
in over press_ramp so that a stroke coming down gives the arm no step to follow."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.sim.scenes import ObstacleScene, WritingPlane


def _stroke() -> tuple[np.ndarray, np.ndarray]:
    """The pen comes down from 5 mm onto the plane and lifts again, at 1 kHz."""
    t = np.linspace(0.0, 1.0, 1001)
    z = 0.005 * np.abs(np.cos(np.pi * t)) ** 3
    return t, np.column_stack([0.05 * t, np.zeros_like(t), z])


def test_without_a_ramp_the_press_is_a_step_at_the_plane() -> None:
    _, x = _stroke()
    plane = WritingPlane()
    x_cmd = plane.command(x)
    on = x[:, 2] <= plane.contact_tol
    assert_allclose(x_cmd[on, 2], x[on, 2] - 5e-4)
    assert_array_equal(x_cmd[~on], x[~on])
    assert np.abs(np.diff(x_cmd[:, 2])).max() > 4e-4  # the step


def test_a_ramp_fades_the_press_in_smoothly_and_presses_as_deep_on_the_plane() -> None:
    t, x = _stroke()
    plane = WritingPlane(press_ramp=2e-3)
    x_cmd = plane.command(x)
    on = x[:, 2] <= plane.contact_tol
    assert_allclose(x_cmd[on, 2], x[on, 2] - 5e-4, atol=1e-15)  # as deep where it writes
    high = x[:, 2] >= plane.contact_tol + 2e-3
    assert_array_equal(x_cmd[high], x[high])  # untouched above the ramp
    assert_array_equal(x_cmd[:, :2], x[:, :2])
    press = x[:, 2] - x_cmd[:, 2]
    assert (press >= 0).all() and (press <= 5e-4).all()
    # twice differentiable: the commanded acceleration stays that of the plan's own order of magnitude
    acc = np.abs(np.gradient(np.gradient(x_cmd[:, 2], t), t)).max()
    plan_acc = np.abs(np.gradient(np.gradient(x[:, 2], t), t)).max()
    step_acc = np.abs(np.gradient(np.gradient(WritingPlane().command(x)[:, 2], t), t)).max()
    assert acc < 3 * plan_acc < step_acc


def test_the_obstacle_scene_still_sets_the_pen_down_unpressed() -> None:
    _, x = _stroke()
    assert_array_equal(ObstacleScene().command(x), x)
