"""idmp.sizing: the kernel count, gains and growth cap a demonstration asks for."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.signal import savgol_filter

import idmp
from idmp import sizing


@pytest.mark.parametrize(
    "duration, expected",
    [(0.5, 20), (1.0, 20), (1.01, 21), (21.54, 431), (60.0, 1200)],
)
def test_kernels_per_second_with_the_papers_count_as_the_floor(duration: float, expected: int) -> None:
    assert sizing.kernels_for(duration) == expected == max(20, math.ceil(20 * duration - 1e-9))


def test_kernels_for_takes_its_rate_and_floor() -> None:
    assert sizing.kernels_for(10.0, per_second=2.0, minimum=5) == 20
    assert sizing.kernels_for(1.0, per_second=2.0, minimum=5) == 5


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: sizing.kernels_for(0.0), "duration must be a finite number > 0 s, got 0.0"),
        (lambda: sizing.kernels_for(float("nan")), "duration must be a finite number > 0 s"),
        (lambda: sizing.kernels_for(3.0, per_second=0.0), "per_second must be a finite number > 0"),
        (lambda: sizing.kernels_for(3.0, minimum=0), "minimum must be an integer >= 1, got 0"),
        (lambda: sizing.gains_for(0), "n_kernels must be an integer >= 1, got 0"),
        (lambda: sizing.increments_for(0), "n_kernels must be an integer >= 1, got 0"),
    ],
)
def test_out_of_range_sizes_are_refused_by_name(call, message: str) -> None:
    with pytest.raises(idmp.ParameterError, match=f"^{message}"):
        call()


def test_gains_are_the_papers_at_20_kernels_and_critically_damped_at_any_count() -> None:
    assert sizing.gains_for(20) == (156.25, 25.0)
    assert sizing.gains_for(5) == (156.25, 25.0)  # below 20 kernels: the paper's
    for n in (21, 40, 108, 300):
        K, D = sizing.gains_for(n)
        assert_allclose(math.sqrt(K), 12.5 * n / 20, rtol=1e-15)  # the spring's bandwidth ~ the kernels'
        assert_allclose(D**2, 4 * K, rtol=1e-14)


def test_increments_cap_is_a_quarter_of_the_base_kernel_count() -> None:
    assert [sizing.increments_for(n) for n in (1, 20, 108, 119)] == [1, 5, 27, 30]


def test_the_ladder_grows_by_a_quarter_from_the_papers_count_to_its_top() -> None:
    assert sizing.kernel_ladder(100) == [20, 25, 31, 39, 49, 61, 76, 95, 100]
    assert sizing.kernel_ladder(20) == [20]
    assert sizing.kernel_ladder(6, minimum=1) == [1, 2, 3, 4, 5, 6]  # at least one more each step
    with pytest.raises(idmp.ParameterError, match="1 <= minimum <= maximum, got 20 and 10"):
        sizing.kernel_ladder(10)


def _long_demo() -> tuple[np.ndarray, ...]:
    """20 s of strokes at 100 Hz: a sum of sines up to 1.3 Hz in each of two axes (like a hand's
    writing), with a sensor's 0.02 mm of noise, and Savitzky-Golay derivatives as ``align`` takes them."""
    t = np.linspace(0.0, 20.0, 2001)
    rng = np.random.default_rng(3)
    f = rng.uniform(0.2, 1.3, (2, 6))
    a = rng.uniform(0.005, 0.02, (2, 6))
    x = np.column_stack([(a[i] * np.sin(2 * np.pi * f[i] * t[:, None] + i)).sum(1) for i in range(2)])
    x += np.linspace(0.0, 0.05, t.size)[:, None] + rng.normal(0.0, 2e-5, x.shape)
    xd, xdd = (savgol_filter(x, 15, 3, deriv=k, delta=t[1], axis=0, mode="interp") for k in (1, 2))
    return t, x, xd, xdd


def test_sized_gains_reproduce_a_long_demonstration_closer_than_the_papers() -> None:
    """The rollout's error is the forcing term's fit error (and the acceleration's noise) filtered by
    the spring K/tau^2: with the paper's K it is integrated over a 20 s demonstration and drifts
    (0.89 mm RMS), with gains_for(n) it is held (0.24 mm)."""
    t, x, xd, xdd = _long_demo()
    n = 100
    errors = {}
    for name, (K, D) in {"paper": (156.25, 25.0), "sized": sizing.gains_for(n)}.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", idmp.DegenerateGoalWarning)
            dmp = idmp.DMP(n, K=K, D=D).fit(t, x, xd, xdd)
        errors[name] = float(np.sqrt(np.mean(np.sum((dmp.rollout(t) - x) ** 2, axis=1))))
    assert errors["sized"] < 0.5 * errors["paper"], errors


def _rms(dmp: idmp.DMP, t: np.ndarray, x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum((dmp.rollout(t) - x) ** 2, axis=1))))


def _sized(n: int) -> idmp.DMP:
    K, D = sizing.gains_for(n)
    return idmp.DMP(n, K=K, D=D)


@pytest.mark.filterwarnings("ignore::idmp.DegenerateGoalWarning")
def test_fewest_kernels_is_the_first_count_on_the_ladder_within_the_tolerance() -> None:
    t, x, xd, xdd = _long_demo()
    tol = 2.5e-4
    dmp = sizing.fewest_kernels(_sized, t, x, xd, xdd, tol=tol, maximum=400)
    ladder = sizing.kernel_ladder(400)
    assert dmp.n_kernels in ladder and _rms(dmp, t, x) <= tol
    for n in ladder[: ladder.index(dmp.n_kernels)]:  # every smaller count, fitted here again, misses it
        assert _rms(_sized(n).fit(t, x, xd, xdd), t, x) > tol
    assert (dmp.K, dmp.D) == sizing.gains_for(dmp.n_kernels)


@pytest.mark.filterwarnings("ignore::idmp.DegenerateGoalWarning")
def test_fewest_kernels_returns_the_top_of_the_ladder_when_none_is_close_enough() -> None:
    t, x, xd, xdd = _long_demo()
    dmp = sizing.fewest_kernels(_sized, t, x, xd, xdd, tol=1e-9, maximum=40)
    assert dmp.n_kernels == 40
    with pytest.raises(idmp.ParameterError, match="tol must be a finite number > 0, got 0"):
        sizing.fewest_kernels(_sized, t, x, tol=0, maximum=40)


@pytest.mark.filterwarnings("ignore::idmp.DegenerateGoalWarning")
def test_fewest_kernels_measures_several_demonstrations_together() -> None:
    t, x, xd, xdd = _long_demo()
    slower = 1.5 * t
    tol = 3e-4
    dmp = sizing.fewest_kernels(_sized, [t, slower], [x, x], tol=tol, maximum=400)
    squared = [np.sum((dmp.rollout(tt, x0=x[0], g=x[-1], tau=tt[-1]) - x) ** 2, axis=1) for tt in (t, slower)]
    assert np.sqrt(np.mean(np.concatenate(squared))) <= tol
