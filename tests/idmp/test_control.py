"""idmp.control: envelope and barrier terms, incremental RBF network, the control law, metrics.

Pure numpy: no simulator.  The closed-loop checks on a rigid-body model are in test_sim.py.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from idmp.control import (
    CONTROLLERS,
    AdaptiveNNController,
    ComputedTorqueController,
    ControllerKind,
    Envelope,
    IncrementalNNController,
    IncrementalRBF,
    NNGains,
    PDController,
    Plan,
    barrier_feedback,
    blf_value,
    envelope_violations,
    first_window_error,
    make_controller,
    nn_step,
    tracking_summary,
    weight_rate,
)
from idmp.control._jit import HAVE_NUMBA
from idmp.control.controllers import _nn_step
from idmp.control.kernels import ct_command, nn_law, pd_law
from idmp.control.plan_arrays import active_features, pack_plan_terms


def test_envelope_shape_and_derivative():
    env = Envelope(v0=0.02, vinf=0.005, kappa=2.0, k1=0.5, k2=1.5)
    t = np.linspace(0, 5, 2001)
    v = env.v(t)
    assert_allclose(v[0], 0.02)
    assert_allclose(v[-1], 0.005, atol=1e-6)
    assert np.all(np.diff(v) < 0)
    assert_allclose(env.v_dot(t)[1:-1], np.gradient(v, t)[1:-1], rtol=1e-3, atol=1e-9)
    lo, up = env.bounds(t)
    assert_allclose(lo[:, 0], -0.5 * v)
    assert_allclose(up[:, 0], 1.5 * v)
    # the bound the proof uses: v'/v >= -kappa
    assert np.all(env.v_dot(t) / v >= -env.kappa)


def test_barrier_grows_without_bound_towards_the_envelope():
    lo, up = np.array([-0.01]), np.array([0.02])  # asymmetric: k1 v = 0.01, k2 v = 0.02
    for bound, sign in ((up[0], 1.0), (lo[0], -1.0)):
        xi = 1.0 - np.logspace(-1, -9, 9)
        F = np.array([barrier_feedback(np.array([x * bound]), lo, up)[0] for x in xi])
        assert np.all(np.sign(F) == sign)  # sign of e, not "positive" as (43) claims
        assert np.all(np.diff(np.abs(F)) > 0)
        assert abs(F[-1]) > 1e6 * abs(F[0])
        assert np.isinf(barrier_feedback(np.array([bound]), lo, up)[0])
        assert np.isinf(blf_value(np.array([bound]), lo, up))
    # the clipped loop version stays finite on and beyond the envelope
    out = barrier_feedback(np.array([0.05]), lo, up, xi_max=0.95)
    assert np.isfinite(out).all() and out[0] > 0


def test_barrier_feedback_is_the_gradient_of_the_blf():
    """F of (43) = dV1/de of (35) with the corrected lower branch: the cross terms cancel in (42)."""
    rng = np.random.default_rng(0)
    lo, up = np.array([-0.01, -0.02, -0.005]), np.array([0.02, 0.01, 0.005])
    for _ in range(20):
        e = rng.uniform(0.9 * lo, 0.9 * up)
        h = 1e-9
        grad = [
            (blf_value(e + h * ei, lo, up, 3.0) - blf_value(e - h * ei, lo, up, 3.0)) / (2 * h)
            for ei in np.eye(3)
        ]
        assert_allclose(grad, barrier_feedback(e, lo, up, 3.0), rtol=1e-5)
    assert blf_value(np.zeros(3), lo, up) == 0.0


def _helix(t, phase=0.0, offset=0.0):
    return np.stack([np.cos(t + phase) + offset, np.sin(t + phase), 0.1 * t], axis=1)


def test_rbf_adds_centres_only_where_a_trajectory_leaves_the_covered_region():
    net = IncrementalRBF(widths=[0.2, 0.2, 0.2], n_out=2, add_radius=1.0)
    za = _helix(np.linspace(0, 6, 600))
    n_a = net.extend(za)
    assert n_a == net.n_centres > 10
    assert net.distance_to_centres(za).max() <= 1.0 + 1e-12  # A is covered
    net.weights[:] = np.random.default_rng(1).normal(size=net.weights.shape)
    centres_a, weights_a = net.centres.copy(), net.weights.copy()
    assert net.extend(za) == 0  # nothing new along A
    assert_array_equal(net.weights, weights_a)

    # B follows A for its first half and then leaves it
    tb = np.linspace(0, 6, 600)
    zb = _helix(tb) + np.where(tb[:, None] > 3.0, [0.0, 0.0, 1.0], 0.0) * (tb[:, None] - 3.0)
    uncovered = net.distance_to_centres(zb) > 1.0
    added = net.extend(zb)
    assert added > 0 and net.n_original == n_a
    assert_array_equal(net.centres[:n_a], centres_a)  # W = [W_ori | W_ex]: old part bit for bit
    assert_array_equal(net.weights[:n_a], weights_a)
    assert_array_equal(net.weights[n_a:], 0.0)
    new = net.centres[n_a:]
    assert np.all(IncrementalRBF([0.2] * 3, 2, centres=centres_a).distance_to_centres(new) > 1.0)
    # every new centre is one of B's uncovered samples
    d = np.min(np.linalg.norm(new[:, None] - zb[uncovered][None], axis=-1), axis=1)
    assert_allclose(d, 0.0, atol=1e-12)
    assert net.distance_to_centres(zb).max() <= 1.0 + 1e-12


def _greedy_centres(z, widths, add_radius, old):
    """The definition of extend, sample by sample: a sample farther than add_radius (in widths)
    from every centre so far -- old and new -- becomes a centre."""
    centres = [c / widths for c in old]
    added = []
    for zi in z / widths:
        if all(((zi - c) ** 2).sum() > add_radius**2 for c in centres):
            centres.append(zi)
            added.append(zi * widths)
    return np.array(added).reshape(-1, len(widths))


def test_rbf_extend_is_the_sample_by_sample_greedy_pass():
    widths = np.array([0.2, 0.3, 0.25])
    t = np.linspace(0, 6, 700)  # more samples than a block of distances to the old centres
    net = IncrementalRBF(widths, 1, add_radius=1.1)
    za = _helix(t)
    net.extend(za)
    assert_array_equal(net.centres, _greedy_centres(za, widths, 1.1, []))
    zb = _helix(t, phase=0.4, offset=0.3) + 0.01 * np.random.default_rng(3).standard_normal((700, 3))
    old = net.centres.copy()
    added = net.extend(zb)
    want = _greedy_centres(zb, widths, 1.1, old)
    assert added == len(want) > 0
    assert_array_equal(net.centres, np.vstack([old, want]))
    assert net.extend(np.empty((0, 3))) == 0


def test_rbf_features_match_definition():
    net = IncrementalRBF([0.5, 2.0], 1, centres=[[0.0, 0.0], [1.0, 1.0]])
    z = np.array([[0.3, -1.0]])
    expect = np.exp(-0.5 * np.array([(0.3 / 0.5) ** 2 + (1 / 2) ** 2, (0.7 / 0.5) ** 2 + (2 / 2) ** 2]))
    assert_allclose(net.features(z)[0], expect)


def _toy_plan(T=50, n=3):
    t = np.arange(T) * 1e-3
    q = 0.1 * np.sin(np.outer(t, np.arange(1, n + 1)))
    return Plan(t, q, np.gradient(q, t, axis=0), np.gradient(np.gradient(q, t, axis=0), t, axis=0))


class _ToyModel:
    """M = diag(m), C = 0, G = g: enough to check the law's bookkeeping."""

    def __init__(self, n=3):
        self.M, self.g = np.diag(np.arange(1.0, n + 1) * 1e-3), np.array([0.1, 0.05, 0.01])[:n]

    def inverse_dynamics(self, q, qd, qdd):
        return self.M @ qdd + self.g

    def terms(self, q, qd):
        T = len(q)
        return np.broadcast_to(self.M, (T, 3, 3)), np.zeros((T, 3, 3)), np.broadcast_to(self.g, (T, 3))


def test_nn_step_is_law_32_and_update_44():
    plan, model = _toy_plan(), _ToyModel()
    gains = NNGains()
    ctrl = IncrementalNNController(Envelope(), gains)
    ctrl.prepare(plan, model)
    rng = np.random.default_rng(2)
    W0 = rng.normal(scale=0.01, size=ctrl.network.weights.shape)
    ctrl.network.weights[:] = W0
    ctrl.prepare(plan, model)  # picks up the weights
    k, q, qd, te = 7, plan.q[7] + 1e-3, plan.qd[7] - 2e-3, np.array([0.01, 0.0, -0.02])
    tau = ctrl.torque(k, q, qd, te)
    ctrl.finish()

    lam, kt, u = gains.Lambda, gains.K_tau, gains.robust_u
    e = plan.q[k] - q
    alpha, delta = plan.qd[k] + lam * e, plan.qd[k] + lam * e - qd
    alpha_dot = plan.qdd[k] + lam * (plan.qd[k] - qd)
    lo, up = ctrl.envelope.bounds(plan.t[k] - plan.t[0])
    S = ctrl.network.features(plan.z[k])
    S = np.where(S >= gains.s_min, S, 0.0)  # the truncation of tiny features
    expect = (
        model.M @ alpha_dot
        + model.g
        + kt * delta
        + barrier_feedback(e, lo[0], up[0], gains.k_b, gains.xi_max)
        - te
        + u * np.tanh(u * delta / gains.robust_varpi)
        + S @ W0
    )
    assert_allclose(tau, expect, rtol=1e-12)
    assert_allclose(
        ctrl.network.weights, W0 + plan.dt * weight_rate(S, delta, W0, ctrl.gamma_s, gains.k_s), rtol=1e-12
    )
    assert np.isfinite(alpha).all()


def test_compiled_step_equals_numpy_source():
    plan, model = _toy_plan(), _ToyModel()
    ctrl = IncrementalNNController()
    ctrl.prepare(plan, model)
    U1, U2 = ctrl._U + 0.01, ctrl._U + 0.01
    c1, c2 = np.ones(1), np.ones(1)
    args = (3, plan.q[3] * 0.9, plan.qd[3], np.zeros(3), ctrl._P, ctrl._SI, ctrl._SV)
    assert_allclose(nn_step(*args, U1, c1, ctrl._p), _nn_step(*args, U2, c2, ctrl._p), rtol=1e-12)
    assert_allclose(U1, U2, rtol=1e-12)
    assert_allclose(c1, c2, rtol=1e-15)


def test_lazy_leakage_equals_dense_update_44():
    """Many steps of the sparse kernel equal the dense Euler integration of (44)."""
    plan, model = _toy_plan(200), _ToyModel()
    gains = NNGains(k_s=5.0, s_min=0.0)  # strong leakage, every centre active
    ctrl = IncrementalNNController(gains=gains)
    ctrl.prepare(plan, model)
    W = ctrl.network.weights.copy()
    rng = np.random.default_rng(4)
    for k in range(200):
        q, qd = plan.q[k] + rng.normal(scale=1e-3, size=3), plan.qd[k] + rng.normal(scale=1e-2, size=3)
        ctrl.torque(k, q, qd, np.zeros(3))
        delta = plan.qd[k] + gains.Lambda * (plan.q[k] - q) - qd
        S = ctrl.network.features(plan.z[k])
        W = W + plan.dt * weight_rate(S, delta, W, ctrl.gamma_s, gains.k_s)
    ctrl.finish()
    assert_allclose(ctrl.network.weights, W, rtol=1e-9, atol=1e-15)


class _DenseToyModel:
    """Constant dense ``M``, ``C`` and ``G`` for ``n`` joints: every term of law (32) is non-zero."""

    def __init__(self, n, seed=5):
        rng = np.random.default_rng(seed)
        A = rng.normal(size=(n, n)) * 1e-2
        self.M, self.C, self.g = (
            A @ A.T + 1e-3 * np.eye(n),
            rng.normal(size=(n, n)) * 1e-3,
            rng.normal(size=n),
        )

    def terms(self, q, qd):
        T = len(q)
        return (
            np.broadcast_to(self.M, (T,) + self.M.shape),
            np.broadcast_to(self.C, (T,) + self.C.shape),
            np.broadcast_to(self.g, (T, len(self.g))),
        )


@pytest.mark.skipif(not HAVE_NUMBA, reason="the claim is about the compiled kernels")
@pytest.mark.parametrize("n, s_min", [(3, 1e-6), (3, 0.0), (2, 1e-6)])
def test_compiled_nn_law_is_nn_step_bit_for_bit(n, s_min):
    """The fused loop's NN law (scalar loops, no temporaries) returns nn_step's torques and leaves its
    weights and leakage scale, bit for bit, step after step: rows with padding, without, n != 3."""
    T = 80
    plan, model = _toy_plan(T, n), _DenseToyModel(n)
    gains = NNGains(s_min=s_min, widths=[0.002] * n + [0.01] * n)  # many centres, few active per step
    ctrl = IncrementalNNController(gains=gains)
    ctrl.prepare(plan, model)
    rng = np.random.default_rng(7)
    ctrl.network.weights[:] = rng.normal(scale=0.05, size=ctrl.network.weights.shape)
    ctrl.prepare(plan, model)  # picks up the weights
    kind, (P, SI, SN, SV, U, c, p) = ctrl.compiled_law()
    assert kind == "nn" and ((SN < SI.shape[1]).any() if s_min else (SN == SI.shape[1]).all())
    U1, c1, U2, c2, tau2 = U.copy(), c.copy(), U.copy(), c.copy(), np.empty(n)
    for k in range(T):
        q, qd = plan.q[k] + rng.normal(scale=2e-3, size=n), plan.qd[k] + rng.normal(scale=2e-2, size=n)
        te = rng.normal(scale=1e-2, size=n) if k % 3 else np.zeros(n)
        tau1 = nn_step(k, q, qd, te, P, SI, SV, U1, c1, p)
        nn_law(k, q, qd, te, P, SI, SN, SV, U2, c2, p, tau2)
        assert_array_equal(tau2, tau1)
        assert_array_equal(U2, U1)
        assert_array_equal(c2, c1)


@pytest.mark.skipif(not HAVE_NUMBA, reason="the claim is about the compiled kernels")
@pytest.mark.parametrize("kp, kd", [(3.0, 0.1), ([3.0, 2.0, 1.0], [0.1, 0.2, 0.05])])
def test_compiled_pd_law_is_pd_torque_bit_for_bit(kp, kd):
    plan, model = _toy_plan(), _DenseToyModel(3)
    ctrl = PDController(kp, kd)
    ctrl.prepare(plan, model)
    kind, arrays = ctrl.compiled_law()
    rng, tau = np.random.default_rng(8), np.empty(3)
    for k in range(len(plan.t)):
        q, qd, te = plan.q[k] + rng.normal(scale=1e-3, size=3), rng.normal(size=3), rng.normal(size=3)
        pd_law(k, q, qd, te, *arrays, tau)
        assert_array_equal(tau, ctrl.torque(k, q, qd, te))


class _CommandRecorder:
    """A model whose inverse dynamics records the acceleration it is asked for (and returns zeros)."""

    def inverse_dynamics(self, q, qd, qdd):
        self.qdd = qdd
        return np.zeros(len(qdd))

    def terms(self, q, qd):
        raise AssertionError("computed torque needs no plan terms")


@pytest.mark.skipif(not HAVE_NUMBA, reason="the claim is about the compiled kernels")
@pytest.mark.parametrize("kp, kd", [(2500.0, 100.0), ([2000.0, 2500.0, 3000.0], [80.0, 100.0, 120.0])])
def test_compiled_ct_command_is_computed_torques_acceleration_bit_for_bit(kp, kd):
    """The fused loop's computed-torque kernel hands the model the acceleration computed_torque does."""
    plan, model = _toy_plan(), _CommandRecorder()
    ctrl = ComputedTorqueController(kp, kd)
    ctrl.prepare(plan, model)
    kind, (D, g) = ctrl.compiled_law()
    assert kind == "ct" and D.shape == (len(plan.t), 9) and D.flags.c_contiguous
    assert_array_equal(D, np.hstack([plan.q, plan.qd, plan.qdd]))
    assert_array_equal(g, np.concatenate([np.broadcast_to(kp, 3), np.broadcast_to(kd, 3)]))
    rng, a = np.random.default_rng(9), np.empty(3)
    for k in range(len(plan.t)):
        scale = 10.0 ** rng.integers(-6, 2, size=3)
        q, qd = plan.q[k] + rng.normal(size=3) * scale, plan.qd[k] + rng.normal(size=3) * scale
        te = rng.normal(size=3)
        assert_array_equal(ctrl.torque(k, q, qd, te), -te)  # the recorder's zeros, minus tau_e_hat
        ct_command(k, q, qd, D, g, a)
        assert_array_equal(a, model.qdd)


def test_a_subclass_with_its_own_torque_is_not_fused():
    class Tweaked(PDController):
        def torque(self, k, q, qd, tau_e_hat):
            return 2.0 * super().torque(k, q, qd, tau_e_hat)

    class TweakedCT(ComputedTorqueController):
        def torque(self, k, q, qd, tau_e_hat):
            return 2.0 * super().torque(k, q, qd, tau_e_hat)

    plan, model = _toy_plan(), _DenseToyModel(3)
    for ctrl, fused in (
        (PDController(), True),
        (Tweaked(), False),
        (IncrementalNNController(), True),
        (ComputedTorqueController(), True),
        (TweakedCT(), False),
    ):
        ctrl.prepare(plan, model)
        assert (ctrl.compiled_law() is not None) == fused


def test_pack_plan_terms_layout():
    plan, model = _toy_plan(5), _ToyModel()
    M, C, G = model.terms(plan.q, plan.qd)
    P = pack_plan_terms(plan.q, plan.qd, plan.qdd, M, C, G, -np.ones((5, 3)), np.ones((5, 3)))
    assert P.shape == (5, 6 * 3 + 2 * 9)
    assert_allclose(P[2, 9:18].reshape(3, 3), model.M)


def test_active_features_list_each_steps_centres_above_the_threshold():
    """Per step: the centres with S >= s_min in increasing order, their values, then padding (N, 0)."""
    rng = np.random.default_rng(2)
    S = rng.random((50, 17)) ** 4
    S[7] = 0.0  # a step with no active centre
    S[9, 3] = 0.25  # exactly at the threshold: active
    idx, val = active_features(S, 0.25)
    assert idx.shape == val.shape == (50, int((S >= 0.25).sum(axis=1).max()))
    for k in range(len(S)):
        j = [i for i in range(S.shape[1]) if S[k, i] >= 0.25]
        assert_array_equal(idx[k], j + [17] * (idx.shape[1] - len(j)))
        assert_array_equal(val[k], [S[k, i] for i in j] + [0.0] * (idx.shape[1] - len(j)))
    idx, val = active_features(S + 0.5, 0.25)  # every centre active everywhere
    assert_array_equal(idx, np.tile(np.arange(17), (50, 1)))
    assert_array_equal(val, S + 0.5)
    idx, val = active_features(np.zeros((4, 5)), 0.1)  # nothing active: one padding column
    assert_array_equal(idx, np.full((4, 1), 5))
    assert_array_equal(val, np.zeros((4, 1)))


def test_lambda_must_exceed_envelope_rate():
    with pytest.raises(ValueError, match="kappa"):
        AdaptiveNNController(Envelope(kappa=5.0), NNGains(Lambda=4.0))


def test_fixed_centre_network_is_a_lattice_that_does_not_grow():
    plan, model = _toy_plan(), _ToyModel()
    ctrl = AdaptiveNNController(n_lattice=2)
    ctrl.prepare(plan, model)
    assert ctrl.network.n_centres == 2**6
    ctrl.prepare(_toy_plan(80), model)
    assert ctrl.network.n_centres == 2**6


def test_envelope_violation_metrics():
    t = np.arange(10) * 0.1
    e = np.zeros((10, 2))
    e[2:4, 0], e[7, 1] = 2.0, -2.0
    lo, up = -np.ones((10, 2)), np.ones((10, 2))
    v = envelope_violations(t, e, lo, up)
    assert v["count"] == 2
    assert_allclose([v["duration"], v["first_time"]], [0.3, 0.2])
    x = np.zeros((10, 3))
    s = tracking_summary(t, e, lo, up, x + [0.0, 0.0, 0.001], x)
    assert_allclose([s["cartesian_rmse"], s["violations"], s["joint0_max"]], [0.001, 2, 2.0])


def _toy_closed_loop(lam_override=None, T=1000):
    """Three decoupled joints, true inertia and gravity 20 % above the nominal model's."""
    plan, model = _toy_plan(T), _ToyModel()
    ctrl = IncrementalNNController()
    ctrl.prepare(plan, model)
    if lam_override is not None:  # bypass the constructor's check on purpose
        ctrl._p[0:3] = lam_override
    M, g = 1.2 * model.M, 1.2 * model.g
    q, qd = plan.q[0] + 2e-3, plan.qd[0].copy()
    lo, up = ctrl.envelope.bounds(plan.t)
    worst = 0.0
    for k in range(T):
        e = plan.q[k] - q
        worst = max(worst, float(np.max(np.where(e > 0, e / up[k], e / lo[k]))))
        if not np.isfinite(worst) or worst > 10:
            break
        tau = ctrl.torque(k, q, qd, np.zeros(3))
        qd = qd + plan.dt * np.linalg.solve(M, tau - g)  # semi-implicit Euler
        q = q + plan.dt * qd
    return worst


def test_consistent_signs_keep_the_error_inside_and_the_printed_L_does_not():
    """alpha = q_d' + Lambda e keeps e inside the envelope; the paper's alpha = q_d' - L e with the
    positive L its text suggests makes e' = delta + L e unstable, whatever the other terms do."""
    assert _toy_closed_loop() < 1.0
    assert not _toy_closed_loop(lam_override=-30.0) < 1.0


def test_make_controller_and_network_state_round_trip():
    from idmp.control import make_controller

    c = make_controller("incremental_nn", envelope={"vinf": 0.004}, gains={"gamma": 10.0})
    assert isinstance(c, IncrementalNNController) and c.envelope.vinf == 0.004 and c.gains.gamma == 10.0
    assert make_controller("pd", kp=2.0).kp == 2.0
    with pytest.raises(ValueError, match="unknown controller"):
        make_controller("lqr")
    net = IncrementalRBF([0.1, 0.2], 3)
    net.extend(np.random.default_rng(0).normal(size=(50, 2)))
    net.weights[:] = 1.5
    back = IncrementalRBF.from_state(net.state())
    for a, b in ((back.centres, net.centres), (back.weights, net.weights), (back.widths, net.widths)):
        assert_array_equal(a, b)
    assert back.n_original == net.n_original and back.add_radius == net.add_radius


def test_controller_kinds_name_every_controller_and_defaults_have_one_definition():
    assert [k.value for k in ControllerKind] == ["pd", "computed_torque", "adaptive_nn", "incremental_nn"]
    assert set(CONTROLLERS) == set(ControllerKind)
    for kind, cls in CONTROLLERS.items():
        assert cls.name == kind.value and type(cls.name) is str
        assert type(make_controller(kind)) is cls and type(make_controller(kind.value)) is cls
    with pytest.raises(ValueError, match="unknown controller 'lqr'; choose from pd, computed_torque"):
        make_controller("lqr")
    assert NNGains().add_radius == inspect.signature(IncrementalRBF).parameters["add_radius"].default
    assert_array_equal(make_controller("pd").kp, inspect.signature(PDController).parameters["kp"].default)
    summary = inspect.signature(tracking_summary).parameters["window"].default
    assert summary == inspect.signature(first_window_error).parameters["window"].default
