"""idmp.control.fit_envelope: an envelope that bounds the pen's distance from the plan, and a barrier
gain that holds the nominal model's error torque at the envelope's clip."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from idmp import ParameterError
from idmp.control import Envelope, NNGains, barrier_feedback, fit_envelope, joint_shares, width_rate


def _plan(T: int = 200, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    J = rng.normal(scale=0.2, size=(T, 3, 3))
    tau = rng.normal(scale=0.3, size=(T, 3))
    return J, tau


def test_inside_the_shares_the_pen_is_within_the_bound_at_every_sample() -> None:
    J, _ = _plan()
    bound = 2e-3
    b = joint_shares(J, bound)
    assert_allclose(b, bound / (3 * np.linalg.norm(J, axis=1).max(axis=0)), rtol=1e-15)
    rng = np.random.default_rng(1)
    for _ in range(200):  # the worst joint errors inside the shares: each at +-b_i
        e = b * rng.choice([-1.0, 1.0], size=3)
        assert (np.linalg.norm(J @ e, axis=1) <= bound * (1 + 1e-12)).all()


def test_the_fitted_envelope_ends_at_the_shares_and_keeps_the_ratio_and_decay() -> None:
    J, tau = _plan()
    base = Envelope()  # v0 / vinf = 4, kappa = 2
    env, gains = fit_envelope(J, tau, 3e-3, model_error=0.2, envelope=base, gains=NNGains())
    b = joint_shares(J, 3e-3)
    _, upper = env.bounds(np.array([50.0]))  # long after the decay
    assert_allclose(upper[0], b, rtol=1e-12)
    lower, _ = env.bounds(np.array([50.0]))
    assert_allclose(-lower[0], b, rtol=1e-12)
    assert_allclose(env.v0 / env.vinf, base.v0 / base.vinf) and env.kappa == base.kappa


def test_the_initial_width_holds_twice_the_initial_error() -> None:
    J, tau = _plan()
    e0 = np.array([0.0, 0.05, -0.01])
    env, _ = fit_envelope(
        J, tau, 3e-3, model_error=0.2, envelope=Envelope(), gains=NNGains(), initial_error=e0
    )
    _, upper = env.bounds(np.array([0.0]))
    assert (upper[0] >= 2 * np.abs(e0) - 1e-15).all() and np.isclose(upper[0, 1], 0.1)


def test_the_barrier_gain_holds_the_model_error_torque_at_the_clip() -> None:
    J, tau = _plan()
    gains = NNGains(k_b=1e-9)  # a floor the rule is above
    env, fitted = fit_envelope(J, tau, 3e-3, model_error=0.2, envelope=Envelope(), gains=gains)
    b = joint_shares(J, 3e-3)
    xi = gains.xi_max
    F = barrier_feedback(xi * b, -b, b, k_b=fitted.k_b)  # independently: (43) at the clip
    need = 0.2 * np.abs(tau).max(axis=0)
    assert (F >= need * (1 - 1e-12)).all()
    assert np.isclose(F / need, 1.0).any()  # and no more than the binding joint needs
    assert fitted.Lambda == gains.Lambda and fitted.gamma == gains.gamma  # nothing else changed


def test_the_barrier_gain_never_drops_below_the_given_one() -> None:
    J, tau = _plan()
    _, fitted = fit_envelope(J, 1e-6 * tau, 3e-3, model_error=0.2, envelope=Envelope(), gains=NNGains())
    assert fitted.k_b == NNGains().k_b


@pytest.mark.parametrize(
    "J, bound, message",
    [
        (np.ones((5, 3, 3)), 0.0, "bound must be a finite number > 0 m, got 0.0"),
        (
            np.concatenate([np.ones((5, 3, 2)), np.zeros((5, 3, 1))], axis=2),
            1e-3,
            r"joint\(s\) \[2\] never move",
        ),
    ],
)
def test_refusals_name_the_value(J: np.ndarray, bound: float, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        joint_shares(J, bound)


def test_the_adaptation_gain_follows_the_widths_the_plan_crosses_a_second() -> None:
    J, tau = _plan(T=400)
    t = np.linspace(0.0, 4.0, 400)
    w = np.array([0.05] * 3 + [0.25] * 3)
    for omega in (2.0, 20.0):  # a slow and a quick plan: q = 0.2 sin(omega t) on every joint
        qd = np.tile(0.2 * omega * np.cos(omega * t)[:, None], 3)
        qdd = np.tile(-0.2 * omega**2 * np.sin(omega * t)[:, None], 3)
        rate = np.sqrt(3 * ((qd[:, 0] / 0.05) ** 2 + (qdd[:, 0] / 0.25) ** 2))  # by hand
        assert_allclose(width_rate(qd, qdd, w), rate, rtol=1e-12)
        _, fitted = fit_envelope(
            J, tau, 3e-3, model_error=0.2, envelope=Envelope(), gains=NNGains(), qd=qd, qdd=qdd
        )
        assert fitted.gamma == max(NNGains().gamma, 3.0 * float(np.median(rate)))
    assert fitted.gamma > 3 * NNGains().gamma  # the quick plan learns faster; the slow one kept 20
    _, kept = fit_envelope(J, tau, 3e-3, model_error=0.2, envelope=Envelope(), gains=NNGains())
    assert kept.gamma == NNGains().gamma  # without the plan's speeds nothing to fit it to
