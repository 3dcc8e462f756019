import numpy as np
import pytest

from idmp import metrics


def test_mse_and_rmse_are_mean_squared_distances():
    a = np.zeros((4, 2))
    b = np.array([[3.0, 4.0], [0, 0], [0, 0], [0, 0]])  # one sample 5 away
    assert metrics.mse(a, b) == pytest.approx(25 / 4)
    assert metrics.rmse(a, b) == pytest.approx(np.sqrt(25 / 4))
    assert metrics.max_deviation(a, b) == pytest.approx(5.0)
    # A planar stroke padded with z = 0 scores as in 2-D.
    assert metrics.mse(np.column_stack([a, np.zeros(4)]), np.column_stack([b, np.zeros(4)])) == pytest.approx(
        25 / 4
    )


def test_dtw_ignores_timing_but_not_shape():
    t = np.linspace(0, 1, 200)
    path = np.column_stack([t, np.sin(3 * t)])
    warped = np.column_stack([t**2, np.sin(3 * t**2)])  # same curve, other timing
    assert metrics.dtw_distance(path, path) == 0.0
    assert metrics.dtw_distance(path, warped) < 0.2 * metrics.dtw_distance(path, path + 0.05)


def test_jerk_cost_of_a_cubic_is_its_closed_form():
    t = np.linspace(0, 1, 2001)
    x = (t**3)[:, None]  # jerk = 6 everywhere: integral of 36 over [0, 1]
    assert metrics.jerk_cost(t, x) == pytest.approx(36.0, rel=2e-2)


def test_shapes_must_match():
    with pytest.raises(ValueError, match="same shape"):
        metrics.mse(np.zeros((3, 2)), np.zeros((4, 2)))
