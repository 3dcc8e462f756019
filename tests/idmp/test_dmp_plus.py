import inspect

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from idmp import DMP, DMPPlus, Solver
from idmp.validation import check_demos
from tests._trajectories import curve


def test_kernels_are_exactly_zero_outside_their_truncated_support():
    t, x = curve()
    plus = DMPPlus(8, truncation=2.0).fit(t, x)
    s = np.linspace(0.005, 1, 500)
    psi = plus.truncated_kernels(s)
    outside = plus.widths_ * (s[:, None] - plus.centres_) ** 2 > 4.0
    assert np.all(psi[outside] == 0) and np.all(psi[~outside] > 0)
    low, high = plus.support()
    assert_allclose(plus.widths_ * (high - plus.centres_) ** 2, 4.0)


def test_local_solver_is_a_weighted_least_squares_fit_per_kernel():
    t, x = curve()
    plus = DMPPlus(6).fit(t, x)
    s, target = plus.targets(check_demos(t, x))
    psi = plus.truncated_kernels(s)
    for i in range(6):
        active = psi[:, i] > 0
        for dim in range(2):
            slope, bias = np.polyfit(s[active], target[active, dim], 1, w=np.sqrt(psi[active, i]))
            assert_allclose(
                [plus.weights_[i, dim], plus.weights_[6 + i, dim]], [slope, bias], rtol=1e-7, atol=1e-9
            )


def test_global_solver_is_least_squares_on_the_dmp_plus_features():
    t, x = curve()
    plus = DMPPlus(6, solver="global").fit(t, x)
    s, target = plus.targets(check_demos(t, x))
    assert_allclose(plus.weights_, np.linalg.lstsq(plus.features(s), target, rcond=None)[0], atol=1e-9)
    assert np.mean((plus.rollout(t) - x) ** 2) < np.mean((DMP(6).fit(t, x).rollout(t) - x) ** 2)


@pytest.mark.parametrize("solver", ["local", "global"])
def test_modify_refits_only_the_kernels_whose_support_overlaps_the_change(solver):
    t, x = curve()
    plus = DMPPlus(15, truncation=2.0, solver=solver).fit(t, x)
    before = plus.weights_.copy()
    late = t > 0.75 * t[-1]
    x_new = x.copy()
    x_new[late, 1] += 0.01 * np.sin(np.pi * (t[late] - t[late][0]) / (t[-1] - t[late][0])) ** 2
    old_error = np.mean((plus.rollout(t) - x_new)[late] ** 2)
    plus.modify(t, x_new, changed=(0.75 * t[-1], t[-1]))
    touched = plus.modified_kernels_
    untouched = np.setdiff1d(np.arange(15), touched)
    assert 0 < touched.size < 15
    assert_array_equal(plus.weights_[untouched], before[untouched])
    assert_array_equal(plus.weights_[15 + untouched], before[15 + untouched])
    assert np.mean((plus.rollout(t) - x_new)[late] ** 2) < 0.2 * old_error


def test_dmp_plus_round_trips_through_save_and_load(tmp_path):
    t, x = curve()
    plus = DMPPlus(7, truncation=2.5, solver="global").fit(t, x)
    plus.save(tmp_path / "plus.npz")
    loaded = DMP.load(tmp_path / "plus.npz")
    assert isinstance(loaded, DMPPlus) and loaded.truncation == 2.5 and loaded.solver == "global"
    assert_array_equal(loaded.rollout(t), plus.rollout(t))


def test_bad_arguments():
    with pytest.raises(ValueError, match="solver must be one of"):
        DMPPlus(5, solver="magic")
    with pytest.raises(ValueError, match="truncation must be a positive number"):
        DMPPlus(5, truncation=0)
    t, x = curve()
    with pytest.raises(
        ValueError, match=r"changed must be a boolean mask of shape \(400,\) or a \(t_start, t_end\) window"
    ):
        DMPPlus(5).fit(t, x).modify(t, x, changed=np.ones(3, bool))


def test_solver_choices_and_the_kernel_count_default_come_from_one_definition():
    assert [m.value for m in Solver] == ["local", "global"] and Solver["global"] == "global"
    assert DMPPlus(solver=Solver["global"]).solver == "global" and type(DMPPlus().solver) is str
    default = inspect.signature(DMP).parameters["n_kernels"].default
    assert inspect.signature(DMPPlus).parameters["n_kernels"].default == default
    assert DMPPlus().n_kernels == DMP().n_kernels
