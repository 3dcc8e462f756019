"""Which task point a skill is executed about (pipeline.sim.placement.Anchor)."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_array_equal

from pipeline.sim.placement import Anchor

#: A stroke in the air that dips 7 mm below its goal on the way (as WPI's Touch recording does).
PLAN = np.array([[0.01, 0.02, 0.03], [0.05, 0.00, -0.004], [0.02, 0.01, 0.003]])
GOAL = PLAN[-1]


def test_origin_keeps_the_task_frame() -> None:
    assert_array_equal(Anchor.origin.point(GOAL, PLAN), [0.0, 0.0, 0.0])


def test_goal_is_the_goal() -> None:
    assert_array_equal(Anchor.goal.point(GOAL, PLAN), GOAL)


def test_lowest_puts_the_goal_over_the_plans_lowest_point() -> None:
    point = Anchor.lowest.point(GOAL, PLAN)
    assert_array_equal(point, [0.02, 0.01, -0.004])
    moved = PLAN - point
    assert moved[:, 2].min() == 0.0  # nothing of the plan under the plane, its lowest point on it
    assert_array_equal(moved[-1, :2], [0.0, 0.0])  # the goal above the placement's translation
    assert_array_equal(GOAL, PLAN[-1])  # the inputs are not moved
