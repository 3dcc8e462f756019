import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.special import expit

import idmp
from idmp import DMP, IDMP, DMPPlus, Primitive, TransitionState, Zeta
from idmp.basis import kernel_activations, normalized_features
from idmp.phase import phase
from idmp.validation import check_demos
from tests._trajectories import curve


@pytest.fixture(scope="module")
def demo():
    t, x = curve()
    dmp = DMP(5).fit(t, x)
    return t, x, dmp


def target_with_bump(t, x, height=0.01):
    bump = height * np.exp(-((((t / t[-1]) - 0.5) / 0.12) ** 2))
    return x + np.column_stack([np.zeros_like(t), bump])


def test_state_zero_is_the_original_dmp_bit_for_bit(demo):
    t, x, dmp = demo
    before = dmp.weights_.copy()
    skill = IDMP(dmp, max_increments=10).fit(t, target_with_bump(t, x))
    assert_array_equal(skill.at(0).rollout(t), DMP(5).fit(t, x).rollout(t))
    assert_array_equal(dmp.weights_, before)  # theta of the original skill is never modified
    assert_array_equal(skill.at(7).weights_, before)


@pytest.mark.parametrize("m", [1, 4, 12])
def test_growth_equals_a_direct_least_squares_solve_on_the_same_features(demo, m):
    t, x, dmp = demo
    x_new = target_with_bump(t, x)
    skill = IDMP(dmp, max_increments=12, feature_scale=2.0, seed=5).fit(t, x_new)
    state = skill.at(m)
    # Independent construction of eqs. (11), (15), (17), (22)-(24).
    s = phase(t - t[0], t[-1] - t[0], dmp.o)
    phi = kernel_activations(s, dmp.centres_, dmp.widths_)
    psi = normalized_features(phi, s)
    eta = expit(phi @ skill.W_e_[:, :m] + skill.beta_e_[:m])
    gamma = (phi.sum(1) + eta.sum(1)) / phi.sum(1)
    upsilon = eta * s[:, None] / eta.sum(1)[:, None]
    target = DMP(5).fit(t, x_new)  # same kernels; only its targets are used
    delta_f = target.targets(check_demos(t, x_new))[1] - psi @ dmp.weights_
    Y = delta_f * (gamma / (1 - gamma))[:, None]
    W = np.linalg.lstsq(np.hstack([psi, -upsilon]), Y, rcond=None)[0]
    assert_allclose(np.vstack([state.theta_C, state.theta_U]), W, rtol=1e-8, atol=1e-8 * np.abs(W).max())


def test_growth_reduces_the_error_and_follows_algorithm_1(demo):
    t, x, dmp = demo
    x_new = target_with_bump(t, x)
    skill = IDMP(dmp, max_increments=20).fit(t, x_new)
    assert skill.n_increments_ == 20 and skill.errors_.shape == (21,)
    assert skill.errors_[-1] < 0.05 * skill.errors_[0]
    rolled = skill.at(20).rollout(t)
    assert skill.errors_[-1] == pytest.approx(np.abs(rolled - x_new).sum(), rel=1e-9)
    # Stop criterion delta: growth stops at the first state below it.
    tol = skill.errors_[6] * 1.0001
    stopped = IDMP(dmp, max_increments=20, tol=tol).fit(t, x_new)
    assert stopped.n_increments_ == int(np.argmax(skill.errors_ < tol))
    assert_allclose(stopped.errors_, skill.errors_[: stopped.n_increments_ + 1])


def test_growth_without_a_tolerance_is_growth_with_one_never_reached_bit_for_bit(demo):
    # Without a tolerance no stop decision waits for the errors, and growth rolls all states out
    # together after the updates; with one, a state at a time. Both must give the same skill.
    t, x, dmp = demo
    x_new = target_with_bump(t, x)
    free = IDMP(dmp, max_increments=15).fit(t, x_new)
    stopping = IDMP(dmp, max_increments=15, tol=1e-300).fit(t, x_new)
    assert stopping.n_increments_ == free.n_increments_ == 15
    assert_array_equal(stopping.errors_, free.errors_)
    for m in (1, 8, 15):
        assert_array_equal(stopping.at(m).theta_U, free.at(m).theta_U)
    # Continued growth appends to the errors and nodes of the first call.
    free.fit(t, x)
    stopping.fit(t, x)
    assert free.n_increments_ == 30 and free.errors_.shape == (31,)
    assert_array_equal(stopping.errors_, free.errors_)
    assert_array_equal(stopping.W_e_, free.W_e_)
    assert free.W_e_.flags.c_contiguous and free.W_e_.shape == (dmp.n_kernels, 30)


def test_the_stop_criterion_is_that_of_the_public_rollouts(demo):
    # Growth rolls out with prepared, forcing-free parts and the forcing term on its own grid;
    # errors_ must be what rolling out every transition state gives (to round-off: growth builds
    # the nodes' activations a column at a time, a state all at once).
    t, x, dmp = demo
    x_new = target_with_bump(t, x)
    skill = IDMP(dmp, max_increments=8).fit(t, x_new)
    xd0 = np.gradient(x_new[:3], t[:3], axis=0, edge_order=2)[0]
    for m in range(9):
        rolled = skill.at(m).rollout(t, x0=x_new[0], g=x_new[-1], tau=t[-1], xd0=xd0)
        assert skill.errors_[m] == pytest.approx(np.abs(rolled - x_new).sum(), rel=1e-12)


def test_growth_on_a_non_uniform_time_grid(demo):
    # A non-uniform grid is integrated on a finer uniform one, so the stop criterion evaluates each
    # state's forcing term there instead of reusing the values at the samples.
    t, x, dmp = demo
    keep = np.r_[0:150, 150 : t.size : 2, t.size - 1]
    t_irregular, x_irregular = t[np.unique(keep)], target_with_bump(t, x)[np.unique(keep)]
    skill = IDMP(dmp, max_increments=6).fit(t_irregular, x_irregular)
    xd0 = np.gradient(x_irregular[:3], t_irregular[:3], axis=0, edge_order=2)[0]
    for m in (0, 3, 6):
        rolled = skill.at(m).rollout(
            t_irregular, x0=x_irregular[0], g=x_irregular[-1], tau=t_irregular[-1], xd0=xd0
        )
        assert skill.errors_[m] == pytest.approx(np.abs(rolled - x_irregular).sum(), rel=1e-12)
    assert skill.errors_[-1] < skill.errors_[0]


def test_the_grown_skill_reproduces_a_demonstration_better_than_the_dmp_it_grew_from(demo):
    t, x, dmp = demo
    skill = IDMP(dmp, max_increments=30).fit(t, x)
    assert np.mean((skill.rollout(t) - x) ** 2) < 0.01 * np.mean((dmp.rollout(t) - x) ** 2)


def test_transition_states_are_primitives_that_generalise_but_are_not_fitted(demo):
    t, x, dmp = demo
    skill = IDMP(dmp, max_increments=5).fit(t, x)
    state = skill.at(5)
    assert isinstance(state, TransitionState) and isinstance(state, Primitive)
    assert not isinstance(state, DMP) and not hasattr(state, "fit")  # grow the IDMP instead
    assert state.base is dmp and state.n_nodes == 5
    assert (state.K, state.D, state.o, state.scaling) == (dmp.K, dmp.D, dmp.o, dmp.scaling)
    moved = state.rollout(np.linspace(0, 3 * t[-1], 800), g=state.g_ + 0.01)
    assert_allclose(moved[-1], state.g_ + 0.01, atol=1e-4)
    with pytest.raises(ValueError, match="m = 6 does not exist"):
        skill.at(6)
    with pytest.raises(ValueError, match="not a transition state: keep growing the IDMP"):
        IDMP(state)


def test_a_dmp_plus_base_is_refused_at_construction(demo):
    t, x, _ = demo
    for solver in ("local", "global"):
        plus = DMPPlus(5, solver=solver).fit(t, x)
        with pytest.raises(ValueError, match=r"plain DMP, not a DMPPlus: .*normalised kernels Psi of eq"):
            IDMP(plus)


def test_zeta_must_keep_the_nodes_positive(demo):
    t, x, dmp = demo
    with pytest.raises(ValueError, match="keeps eta > 0"):
        IDMP(dmp, zeta="tanh")
    skill = IDMP(dmp, max_increments=8, zeta="softplus").fit(t, target_with_bump(t, x))
    assert skill.errors_[-1] < skill.errors_[0]


def test_multi_style_shares_the_features_and_solves_every_style_at_once(demo):
    t, x, dmp = demo
    styles = {"up": target_with_bump(t, x, 0.01), "down": target_with_bump(t, x, -0.015)}
    multi = IDMP(dmp, max_increments=10, seed=3).fit_styles(t, styles)
    up, down = multi.style("up"), multi.style("down")
    assert_array_equal(up.W_e, down.W_e)
    assert_array_equal(up.beta_e, down.beta_e)
    # One least-squares solve with one right-hand side per style equals separate solves on the
    # common features.
    alone = IDMP(dmp, max_increments=10, seed=3).fit(t, styles["up"])
    assert_allclose(up.rollout(t), alone.rollout(t), atol=1e-10)
    for name, target in styles.items():
        assert np.mean((multi.style(name).rollout(t) - target) ** 2) < 0.05 * np.mean(
            (dmp.rollout(t) - target) ** 2
        )
    with pytest.raises(ValueError, match="several styles"):
        multi.at(3)
    with pytest.raises(ValueError, match="several styles"):
        multi.rollout(t)
    with pytest.raises(ValueError, match="unknown style 'left'"):
        multi.style("left")
    with pytest.raises(ValueError, match="continue with the same styles"):
        multi.fit_styles(t, {"left": styles["up"], "right": styles["down"]})


def test_interpolation_endpoints_are_the_styles_and_the_path_is_continuous(demo):
    t, x, dmp = demo
    multi = IDMP(dmp, max_increments=10).fit_styles(
        t, {"a": target_with_bump(t, x, 0.01), "b": target_with_bump(t, x, -0.01)}
    )
    assert_allclose(multi.interpolate("a", "b", 0.0).rollout(t), multi.style("a").rollout(t), atol=1e-14)
    assert_allclose(multi.interpolate("a", "b", 1.0).rollout(t), multi.style("b").rollout(t), atol=1e-14)
    shapes = [multi.interpolate("a", "b", alpha).rollout(t) for alpha in np.linspace(0, 1, 11)]
    steps = [np.abs(q - p).max() for p, q in zip(shapes, shapes[1:])]
    assert max(steps) <= 3 * np.abs(shapes[-1] - shapes[0]).max() / 10
    with pytest.raises(ValueError, match="alpha must lie in"):
        multi.interpolate("a", "b", 1.5)


def test_save_load_round_trip_and_continued_growth(demo, tmp_path):
    t, x, dmp = demo
    first, newer = target_with_bump(t, x, 0.01), target_with_bump(t, x, 0.02)
    skill = IDMP(dmp, max_increments=6, seed=9).fit(t, first)
    skill.save(tmp_path / "skill.npz")
    loaded = IDMP.load(tmp_path / "skill.npz")
    for m in range(7):
        assert_array_equal(loaded.at(m).rollout(t), skill.at(m).rollout(t))
    assert_array_equal(loaded.errors_, skill.errors_)
    loaded.fit(t, newer)
    skill.fit(t, newer)  # the same skill, never saved
    assert loaded.n_increments_ == 12
    for m in (3, 6, 9, 12):
        assert_allclose(loaded.at(m).rollout(t), skill.at(m).rollout(t), atol=1e-12)
    assert_array_equal(
        loaded.at(3).rollout(t), IDMP(dmp, max_increments=6, seed=9).fit(t, first).at(3).rollout(t)
    )
    assert np.mean((loaded.rollout(t) - newer) ** 2) < np.mean((loaded.at(6).rollout(t) - newer) ** 2)


def test_bad_arguments(demo, tmp_path):
    t, x, dmp = demo
    with pytest.raises(ValueError, match="grows a fitted DMP"):
        IDMP(DMP(5))
    with pytest.raises(ValueError, match="max_increments must be an integer >= 0"):
        IDMP(dmp, max_increments=-1)
    with pytest.raises(ValueError, match="target has 3 dimensions, the skill has 2"):
        IDMP(dmp).fit(t, np.zeros((t.size, 3)))
    with pytest.raises(ValueError, match="NaN or inf"):
        IDMP(dmp).fit(t, np.full_like(x, np.nan))
    dmp.save(tmp_path / "dmp.npz")
    with pytest.raises(ValueError, match=r"holds a DMP \(format idmp.DMP/1\), not an IDMP"):
        IDMP.load(tmp_path / "dmp.npz")


def test_zeta_is_a_str_enum_and_the_skill_stores_a_plain_string(demo):
    t, x, dmp = demo
    assert [m.value for m in Zeta] == ["logistic", "softplus"]
    by_member = IDMP(dmp, max_increments=3, zeta=Zeta.softplus).fit(t, target_with_bump(t, x))
    by_name = IDMP(dmp, max_increments=3, zeta="softplus").fit(t, target_with_bump(t, x))
    assert type(by_member.zeta) is str and by_member.zeta == "softplus"
    assert_array_equal(by_member.rollout(t), by_name.rollout(t))


def _letters_like(t):
    base = np.column_stack([np.sin(np.pi * t), t**2]) * 0.05
    styles = {
        k: base + 0.01 * np.column_stack([np.sin((j + 2) * np.pi * t) ** 2, np.cos((j + 1) * np.pi * t) - 1])
        for j, k in enumerate("wzkl")
    }
    return idmp.DMP(n_kernels=10).fit(t, base), styles


def test_a_style_added_later_equals_growing_it_with_the_others():
    """add_style: the new style's states equal fit_styles with every style from the start (the nodes are
    data-independent, each style its own least squares); the stored styles' states stay bit for bit."""
    t = np.linspace(0.0, 1.0, 300)
    dmp, styles = _letters_like(t)
    full = idmp.IDMP(dmp, max_increments=8, tol=None, seed=0).fit_styles(t, styles)
    part = idmp.IDMP(dmp, max_increments=8, tol=None, seed=0).fit_styles(t, {k: styles[k] for k in "wzk"})
    before = {(k, m): part.style(k, m).rollout(t) for k in "wzk" for m in range(9)}
    part.add_style("l", t, styles["l"])
    assert part.styles_ == full.styles_ == list("wzkl")
    for m in range(9):
        for k in "wzkl":
            assert_allclose(part.style(k, m).rollout(t), full.style(k, m).rollout(t), rtol=0, atol=1e-9)
        for k in "wzk":
            assert_array_equal(part.style(k, m).rollout(t), before[k, m])


def test_add_style_refuses_a_known_name_and_an_ungrown_skill():
    t = np.linspace(0.0, 1.0, 300)
    dmp, styles = _letters_like(t)
    with pytest.raises(idmp.ParameterError, match="needs a grown skill"):
        idmp.IDMP(dmp, max_increments=3).add_style("w", t, styles["w"])
    grown = idmp.IDMP(dmp, max_increments=3, tol=None).fit_styles(t, {"w": styles["w"]})
    with pytest.raises(idmp.ParameterError, match="already has a style 'w'"):
        grown.add_style("w", t, styles["w"])
