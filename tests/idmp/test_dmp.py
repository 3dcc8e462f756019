import inspect
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.integrate import solve_ivp

from idmp import DMP, DegenerateGoalWarning, Placement, Scaling
from idmp.basis import kernel_activations, normalized_features
from idmp.integrate import integrate_uniform
from idmp.phase import phase
from idmp.primitive import PreparedRollout
from idmp.scaling import rotation_between
from idmp.validation import check_demos
from tests._trajectories import curve, curve_3d


def independent_rollout(dmp, t, x0, g, tau, xd0):
    """Eq. (1) integrated by an adaptive Runge-Kutta solver, to tight tolerances."""
    gain = dmp.gain(x0, g)
    d = x0.size

    def rhs(time, z):
        x, v = z[:d], z[d:]
        s = np.exp(-dmp.o * time / tau)
        f = dmp.forcing(np.array([s]))[0]
        extra = -dmp.K * (g - x0) * s if dmp.scaling == "none" else 0.0
        return np.concatenate([v / tau, (dmp.K * (g - x) - dmp.D * v + extra + gain @ f) / tau])

    sol = solve_ivp(
        rhs, (t[0], t[-1]), np.concatenate([x0, tau * xd0]), t_eval=t, method="DOP853", rtol=1e-11, atol=1e-13
    )
    return sol.y[:d].T


@pytest.mark.parametrize("scaling", ["diagonal", "none", "rotation"])
def test_rollout_matches_an_independent_ode_solve_with_new_start_goal_and_duration(scaling):
    t, x = curve_3d()
    dmp = DMP(15, scaling=scaling).fit(t, x)
    x0 = x[0] + np.array([0.01, -0.02, 0.005])
    g = x[-1] + np.array([-0.03, 0.02, 0.01])
    tau = 2.0
    t_new = np.linspace(0.0, tau * 1.2, 700)
    xd0 = np.array([0.01, 0.0, -0.02])
    reference = independent_rollout(dmp, t_new, x0, g, tau, xd0)
    error = np.abs(dmp.rollout(t_new, x0=x0, g=g, tau=tau, xd0=xd0) - reference).max()
    assert error < 1e-4 * np.ptp(reference)
    # The first-order hold is second-order accurate: 4 times the samples, ~16 times less error.
    t_fine = np.linspace(0.0, tau * 1.2, 4 * 699 + 1)
    fine_error = np.abs(dmp.rollout(t_fine, x0=x0, g=g, tau=tau, xd0=xd0)[::4] - reference).max()
    assert fine_error < error / 10


def test_rollout_on_a_non_uniform_grid_matches_the_ode_solve():
    t, x = curve()
    dmp = DMP(10).fit(t, x)
    rng = np.random.default_rng(3)
    t_irregular = np.sort(np.concatenate([[0.0, 1.5], rng.uniform(0.0, 1.5, 300)]))
    reference = independent_rollout(dmp, t_irregular, dmp.x0_, dmp.g_, dmp.tau_, dmp.xd0_)
    assert_allclose(dmp.rollout(t_irregular), reference, atol=1e-6, rtol=0)


def test_features_sum_to_the_phase_eq7():
    s = phase(np.linspace(0, 1, 50), 1.0, 4.6)
    dmp = DMP(7).fit(*curve())
    assert_allclose(dmp.features(s).sum(axis=1), s, rtol=1e-12)


def test_weights_are_the_least_squares_solution_of_eq4_with_the_corrected_target_eq5():
    t, x = curve()
    dmp = DMP(12).fit(t, x)
    tau = t[-1]
    s = np.exp(-dmp.o * t / tau)
    xd = np.gradient(x, t, axis=0, edge_order=2)
    xdd = np.gradient(xd, t, axis=0, edge_order=2)
    x0, g = x[0], x[-1]
    target = (tau**2 * xdd - dmp.K * (g - x) + dmp.D * tau * xd) / (g - x0)
    psi = normalized_features(kernel_activations(s, dmp.centres_, dmp.widths_), s)
    assert_allclose(dmp.weights_, np.linalg.lstsq(psi, target, rcond=None)[0], rtol=1e-9, atol=1e-9)


def test_the_papers_printed_sign_of_eq5_does_not_reproduce_the_demonstration():
    t, x = curve()
    dmp = DMP(30).fit(t, x)
    good = np.mean((dmp.rollout(t) - x) ** 2)
    tau, x0, g = t[-1], x[0], x[-1]
    xd = np.gradient(x, t, axis=0, edge_order=2)
    xdd = np.gradient(xd, t, axis=0, edge_order=2)
    printed = (tau**2 * xdd - dmp.K * (g - x) - dmp.D * tau * xd) / (g - x0)  # "- D v" as printed
    s = np.exp(-dmp.o * t / tau)
    wrong = DMP(30).fit(t, x)
    wrong.weights_ = np.linalg.lstsq(wrong.features(s), printed, rcond=None)[0]
    bad = np.mean((wrong.rollout(t) - x) ** 2)
    assert good < 1e-8 and bad > 1e4 * good


def test_fit_from_several_demonstrations_solves_one_least_squares_problem():
    t, x = curve()
    t2 = np.linspace(0.0, 1.8, 500)  # another duration and sampling
    x2 = curve(500, 1.8)[1] + 0.004 * np.sin(np.pi * t2 / 1.8)[:, None] ** 2
    both = DMP(10).fit([t, t2], [x, x2])
    single = [DMP(10).fit(ti, xi).targets(check_demos(ti, xi)) for ti, xi in ((t, x), (t2, x2))]
    s = np.concatenate([single[0][0], single[1][0]])
    target = np.concatenate([single[0][1], single[1][1]])
    assert_allclose(both.weights_, np.linalg.lstsq(both.features(s), target, rcond=None)[0], atol=1e-9)
    assert_allclose(both.x0_, (x[0] + x2[0]) / 2)
    assert both.tau_ == pytest.approx((1.5 + 1.8) / 2)


def test_demonstrations_that_differ_by_an_affine_scaling_share_one_forcing_term():
    t, x = curve()
    x2 = x * np.array([1.3, 0.7]) + 0.01  # same shape, other start and goal: eq. (5) gives the same target
    assert_allclose(DMP(10).fit([t, t], [x, x2]).weights_, DMP(10).fit(t, x).weights_, rtol=1e-8, atol=1e-8)


def test_diagonal_scaling_scales_each_dimension_exactly():
    t, x = curve()
    dmp = DMP(15).fit(t, x)
    c = np.array([2.0, -0.5])
    g = dmp.x0_ + c * (dmp.g_ - dmp.x0_)
    scaled = dmp.rollout(t, g=g, xd0=c * dmp.xd0_)
    assert_allclose(scaled - dmp.x0_, c * (dmp.rollout(t) - dmp.x0_), atol=1e-12)


def test_rotation_scaling_rotates_and_scales_the_whole_trajectory():
    t, x = curve()
    dmp = DMP(15, scaling="rotation").fit(t, x)
    R = np.array([[0.0, -1.0], [1.0, 0.0]]) * 1.5  # 90 degrees, 1.5 times longer
    g = dmp.x0_ + R @ (dmp.g_ - dmp.x0_)
    moved = dmp.rollout(t, g=g, xd0=R @ dmp.xd0_)
    assert_allclose(moved - dmp.x0_, (dmp.rollout(t) - dmp.x0_) @ R.T, atol=1e-12)


def test_rotation_between_maps_one_direction_onto_the_other_in_3d():
    rng = np.random.default_rng(0)
    for _ in range(5):
        a, b = rng.normal(size=3), rng.normal(size=3)
        R = rotation_between(a, b)
        assert_allclose(R @ (a / np.linalg.norm(a)), b / np.linalg.norm(b), atol=1e-12)
        assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
    R = rotation_between(np.array([1.0, 0, 0]), np.array([-1.0, 0, 0]))
    assert_allclose(R @ np.array([1.0, 0, 0]), [-1, 0, 0], atol=1e-12)


def test_duration_scaling_is_exact():
    t, x = curve()
    dmp = DMP(15).fit(t, x)
    slow = dmp.rollout(2 * t, tau=2 * dmp.tau_, xd0=dmp.xd0_ / 2)
    assert_allclose(slow, dmp.rollout(t), atol=1e-12)


def test_start_equal_to_goal_in_a_dimension_warns_and_still_reproduces():
    t, x = curve(closed_y=True)  # y starts and ends at 0
    with pytest.warns(DegenerateGoalWarning, match=r"dimension\(s\) 1"):
        dmp = DMP(25).fit(t, x)
    assert_array_equal(dmp.degenerate_, [False, True])
    assert np.mean((dmp.rollout(t) - x) ** 2) < 1e-8
    moved = dmp.rollout(t, g=dmp.g_ + np.array([0.0, 0.02]))
    assert np.all(np.isfinite(moved))
    assert moved[-1, 1] == pytest.approx(0.02, abs=2e-3)  # still converges to the goal


def test_a_closed_stroke_under_rotation_scaling_warns_and_keeps_its_shape():
    t, x = curve(closed_y=True)
    x = x - x[0]
    x[:, 0] = 0.03 * np.sin(np.pi * t / t[-1]) ** 2  # back to the start: g == x0 in every dimension
    with pytest.warns(DegenerateGoalWarning):
        dmp = DMP(25, scaling="rotation").fit(t, x)
    assert dmp.degenerate_.all()
    assert np.mean((dmp.rollout(t) - x) ** 2) < 1e-8


def test_pastor_form_converges_to_a_new_goal_without_dividing_by_g_minus_x0():
    t, x = curve(closed_y=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dmp = DMP(25, scaling="none").fit(t, x)
    assert np.mean((dmp.rollout(t) - x) ** 2) < 1e-8
    t_long = np.linspace(0, 3 * t[-1], 900)
    assert_allclose(dmp.rollout(t_long, g=np.array([0.1, 0.03]))[-1], [0.1, 0.03], atol=1e-3)


def test_random_kernel_placement_is_seeded():
    t, x = curve()
    a, b, c = (DMP(8, placement="random", seed=s).fit(t, x) for s in (1, 1, 2))
    assert_array_equal(a.centres_, b.centres_)
    assert_array_equal(a.widths_, b.widths_)
    assert not np.allclose(a.centres_, c.centres_)
    assert np.all((a.centres_ > 0) & (a.centres_ <= 1)) and np.all(a.widths_ > 0)


def test_rollout_returns_consistent_derivatives():
    t, x = curve()
    dmp = DMP(20).fit(t, x)
    fine = np.linspace(0, t[-1], 4000)
    y, yd, ydd = dmp.rollout(fine, derivatives=True)
    assert_allclose(yd, np.gradient(y, fine, axis=0, edge_order=2), atol=1e-4 * np.abs(yd).max())
    assert_allclose(
        ydd[5:-5], np.gradient(yd, fine, axis=0, edge_order=2)[5:-5], atol=1e-3 * np.abs(ydd).max()
    )


@pytest.mark.parametrize("scaling", ["diagonal", "none", "rotation"])
def test_a_prepared_rollout_is_the_rollout_bit_for_bit(scaling):
    # IDMP growth prepares its stop-criterion rollouts once and integrates a new forcing term per
    # increment; the pipeline's results depend on those being exactly the public rollout's.
    t, x = curve()
    dmp = DMP(12, scaling=scaling).fit(t, x)
    irregular = np.sort(np.concatenate([t[:150], t[150::3]]))
    for times in (t, irregular, 2.0 * t + 0.5):
        args = {"x0": x[0] + 0.01, "g": x[-1] - 0.02, "tau": 1.7, "xd0": np.array([0.1, -0.2])}
        plan = PreparedRollout(dmp, times, **args)
        assert plan.uniform == (times is not irregular)
        assert_array_equal(plan.positions(dmp.forcing(plan.s)), dmp.rollout(times, **args))
        y, yd, ydd = dmp.rollout(times, derivatives=True, **args)
        assert_array_equal(y, dmp.rollout(times, **args))
        f_at_t = None if plan.uniform else dmp.forcing(phase(plan.t, plan.tau, dmp.o))
        for mine, public in zip(plan.derivatives(dmp.forcing(plan.s), f_at_t), (y, yd, ydd)):
            assert_array_equal(mine, public)


def test_rollouts_integrated_together_are_each_rollout_bit_for_bit():
    # IDMP growth without a tolerance integrates the stop-criterion rollouts of all its states in
    # one filter pass; every one must be what rolling it out alone gives.
    t, x = curve()
    dmp = DMP(12).fit(t, x)
    rng = np.random.default_rng(4)
    forcings = [dmp.forcing(phase(t, t[-1], dmp.o)) * (1.0 + 0.1 * rng.standard_normal()) for _ in range(5)]
    irregular = np.sort(np.concatenate([t[:150], t[150::3]]))
    for times in (t, irregular):
        plan = PreparedRollout(dmp, times, x0=x[0] + 0.01, g=x[-1] - 0.02, tau=1.7, xd0=np.array([0.1, -0.2]))
        fs = forcings if plan.uniform else [dmp.forcing(plan.s) * (1.0 + 0.1 * k) for k in range(5)]
        together = plan.positions_many(fs)
        assert len(together) == 5
        for f, x_k in zip(fs, together):
            assert_array_equal(x_k, plan.positions(f))
    assert plan.positions_many([]) == []


def test_position_only_integration_skips_the_velocity_filter_and_nothing_else():
    u = np.random.default_rng(0).standard_normal((200, 2))
    x, v = integrate_uniform(0.01, u, np.array([0.1, 0.2]), np.array([0.0, 1.0]), 1.5, 156.25, 25.0)
    x_only, none = integrate_uniform(
        0.01, u, np.array([0.1, 0.2]), np.array([0.0, 1.0]), 1.5, 156.25, 25.0, velocity=False
    )
    assert none is None
    assert_array_equal(x_only, x)


def test_save_and_load_round_trip(tmp_path):
    t, x = curve_3d()
    dmp = DMP(9, placement="random", scaling="rotation", seed=4).fit(t, x)
    dmp.save(tmp_path / "skill.npz")
    loaded = DMP.load(tmp_path / "skill.npz")
    assert_array_equal(loaded.rollout(t), dmp.rollout(t))
    assert loaded.scaling == "rotation" and loaded.seed == 4
    assert not list(tmp_path.glob("*.tmp"))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: DMP(0), "n_kernels must be an integer >= 1"),
        (lambda: DMP(5, K=-1), "K must be a positive number"),
        (lambda: DMP(5, scaling="affine"), "scaling must be one of"),
        (lambda: DMP(5).fit(np.arange(10.0), np.zeros((9, 2))), r"x must have shape \(T, d\) = \(10, d\)"),
        (lambda: DMP(5).fit(np.arange(10.0)[::-1], np.zeros((10, 2))), "strictly increasing"),
        (lambda: DMP(5).fit(np.zeros((10, 2)), np.zeros((10, 2))), "1-D array"),
        (
            lambda: DMP(5).fit(np.arange(10.0), np.where(np.arange(20).reshape(10, 2) == 7, np.nan, 1.0)),
            "NaN or inf at sample 3",
        ),
        (lambda: DMP(5).rollout(np.arange(10.0)), "not fitted yet"),
        (
            lambda: DMP(5).fit(*curve()).rollout(np.linspace(0, 1, 10), g=[1.0, 2.0, 3.0]),
            "g must have 2 elements",
        ),
        (
            lambda: DMP(5).fit([np.arange(10.0)], [np.zeros((10, 2)), np.zeros((10, 2))]),
            "1 time arrays for 2 demonstrations",
        ),
    ],
)
def test_bad_arguments_raise_a_value_error_that_says_what_is_wrong(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_load_refuses_a_file_that_is_not_a_skill(tmp_path):
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not a skill saved by idmp"):
        DMP.load(tmp_path / "other.npz")
    with pytest.raises(ValueError, match="no saved skill"):
        DMP.load(tmp_path / "missing.npz")


def test_choices_are_str_enums_that_accept_plain_strings_and_store_plain_strings():
    assert [m.value for m in Placement] == ["time", "random"]
    assert [m.value for m in Scaling] == ["diagonal", "none", "rotation"]
    t, x = curve()
    by_name = DMP(6, placement="random", scaling="none", seed=2).fit(t, x)
    by_member = DMP(6, placement=Placement.random, scaling=Scaling.none, seed=2).fit(t, x)
    assert_array_equal(by_member.rollout(t), by_name.rollout(t))
    assert type(by_member.placement) is str and by_member.placement == "random"
    assert type(by_member.scaling) is str and by_member.scaling == "none"
    with pytest.raises(ValueError, match="placement must be one of 'time', 'random', got 'grid'"):
        DMP(5, placement="grid")


def test_the_default_phase_decay_ends_the_movement_at_one_percent():
    assert inspect.signature(DMP).parameters["o"].default == DMP().o == 4.6
    assert phase(np.array([1.5]), 1.5, DMP().o)[0] == pytest.approx(0.01, rel=0.01)
