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
    [(0.5, 20), (4.0, 20), (4.01, 21), (21.54, 108), (60.0, 300)],
)
def test_kernels_per_second_with_the_papers_count_as_the_floor(duration: float, expected: int) -> None:
    assert sizing.kernels_for(duration) == expected == max(20, math.ceil(5 * duration - 1e-9))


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


def test_increments_cap_is_the_base_kernel_count() -> None:
    assert [sizing.increments_for(n) for n in (1, 20, 108)] == [1, 20, 108]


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
    n = sizing.kernels_for(t[-1])
    assert n == 100
    errors = {}
    for name, (K, D) in {"paper": (156.25, 25.0), "sized": sizing.gains_for(n)}.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", idmp.DegenerateGoalWarning)
            dmp = idmp.DMP(n, K=K, D=D).fit(t, x, xd, xdd)
        errors[name] = float(np.sqrt(np.mean(np.sum((dmp.rollout(t) - x) ** 2, axis=1))))
    assert errors["sized"] < 0.5 * errors["paper"], errors
