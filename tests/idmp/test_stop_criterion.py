"""Algorithm 1's stop criterion in the trajectory's units: RMS and maximum deviation beside the paper's
sum, each checked against rollouts of the transition states made independently."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from idmp import DMP, IDMP, ParameterError, StopCriterion, stop_error
from tests._trajectories import curve


def _deviation(skill: IDMP, m: int, t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """x^N - x of transition state m, rolled out by itself to the target's start, goal and duration
    (the growth's own rollouts also start at the target's velocity: ~1e-8 relative apart)."""
    return skill.at(m).rollout(t, x0=x[0], g=x[-1], tau=t[-1]) - x


@pytest.fixture(scope="module")
def task() -> tuple[np.ndarray, np.ndarray, DMP, np.ndarray]:
    t, x = curve()
    x_new = x + 0.01 * np.sin(np.pi * t / t[-1])[:, None] ** 2
    return t, x, DMP(n_kernels=8).fit(t, x), x_new


@pytest.mark.parametrize("criterion", list(StopCriterion))
def test_errors_are_the_criterion_of_each_transition_state(task, criterion: StopCriterion) -> None:
    t, _, dmp, x_new = task
    skill = IDMP(dmp, max_increments=6, criterion=criterion).fit(t, x_new)
    for m in range(skill.n_increments_ + 1):
        deviation = _deviation(skill, m, t, x_new)
        d = np.linalg.norm(deviation, axis=1)
        expected = {
            StopCriterion.sum: np.abs(deviation).sum(),
            StopCriterion.rms: np.sqrt(np.mean(d**2)),
            StopCriterion.max: d.max(),
        }[criterion]
        assert_allclose(skill.errors_[m], expected, rtol=1e-6, err_msg=f"m = {m}")


def test_the_sum_does_not_change_with_the_criterion_argument(task) -> None:
    """criterion='sum' is Algorithm 1 as before, bit for bit."""
    t, _, dmp, x_new = task
    default = IDMP(dmp, max_increments=6, seed=3).fit(t, x_new)
    named = IDMP(dmp, max_increments=6, seed=3, criterion="sum").fit(t, x_new)
    assert np.array_equal(default.errors_, named.errors_)


def test_rms_and_max_do_not_depend_on_the_sample_count(task) -> None:
    """The same motion sampled 4x as densely: the sum grows about 4x, the RMS and max stay."""
    t, x, dmp, x_new = task
    fine = np.linspace(t[0], t[-1], 4 * len(t))
    x_fine = np.column_stack([np.interp(fine, t, x_new[:, i]) for i in range(x_new.shape[1])])
    coarse, dense = [
        {c: IDMP(dmp, max_increments=0, criterion=c).fit(tt, xx).errors_[0] for c in StopCriterion}
        for tt, xx in ((t, x_new), (fine, x_fine))
    ]
    assert 3.5 < dense[StopCriterion.sum] / coarse[StopCriterion.sum] < 4.5
    assert_allclose(dense[StopCriterion.rms], coarse[StopCriterion.rms], rtol=0.02)
    assert_allclose(dense[StopCriterion.max], coarse[StopCriterion.max], rtol=0.02)


@pytest.mark.parametrize("criterion", [StopCriterion.rms, StopCriterion.max])
def test_growth_stops_at_the_first_state_within_the_tolerance(task, criterion: StopCriterion) -> None:
    t, _, dmp, x_new = task
    free = IDMP(dmp, max_increments=15, criterion=criterion).fit(t, x_new)
    tol = float(np.median(free.errors_))  # reached part-way
    stopped = IDMP(dmp, max_increments=15, tol=tol, criterion=criterion).fit(t, x_new)
    first = int(np.argmax(free.errors_ < tol))
    assert stopped.n_increments_ == first and stopped.errors_[-1] < tol <= stopped.errors_[-2]


def test_stop_error_of_known_deviations() -> None:
    deviations = [np.array([[3.0, 4.0], [0.0, 0.0]]), np.array([[0.0, 1.0]])]
    assert stop_error(deviations, StopCriterion.sum) == 8.0
    assert_allclose(stop_error(deviations, StopCriterion.rms), np.sqrt((25 + 0 + 1) / 3))
    assert stop_error(deviations, StopCriterion.max) == 5.0


def test_a_saved_skill_keeps_its_criterion(task, tmp_path) -> None:
    t, _, dmp, x_new = task
    skill = IDMP(dmp, max_increments=3, tol=1e-3, criterion="rms").fit(t, x_new)
    skill.save(tmp_path / "skill.npz")
    loaded = IDMP.load(tmp_path / "skill.npz")
    assert loaded.criterion is StopCriterion.rms and loaded.tol == 1e-3


def test_an_unknown_criterion_is_refused_by_name(task) -> None:
    with pytest.raises(ParameterError, match=r"criterion must be one of 'sum', 'rms', 'max'.*got 'mean'"):
        IDMP(task[2], criterion="mean")
