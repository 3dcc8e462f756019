"""The task frame's path helpers against their closed forms."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.geometry.paths import as3d, minimum_jerk


def test_minimum_jerk_is_the_quintic_with_resting_ends() -> None:
    u = np.linspace(0, 1, 1001)
    s = minimum_jerk(u)
    assert_allclose(s, 10 * u**3 - 15 * u**4 + 6 * u**5, atol=1e-15)
    assert s[0] == 0 and s[-1] == 1 and np.all(np.diff(s) >= 0)
    velocity = 30 * u**2 - 60 * u**3 + 30 * u**4  # d/du, zero at both ends
    assert_allclose(np.gradient(s, u)[1:-1], velocity[1:-1], atol=1e-5)
    assert_array_equal(minimum_jerk(np.array([-0.5, 1.5])), [0.0, 1.0])  # held at rest outside [0, 1]


def test_as3d_lifts_planar_paths_into_the_plane_z_0() -> None:
    xy = np.arange(10.0).reshape(5, 2)
    assert_array_equal(as3d(xy), np.column_stack([xy, np.zeros(5)]))
    assert_array_equal(as3d(np.arange(3.0)), [[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    xyzw = np.arange(20.0).reshape(5, 4)
    assert_array_equal(as3d(xyzw), xyzw[:, :3])
