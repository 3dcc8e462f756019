"""pipeline.sim: the arm's URDF and kinematics, its rigid-body models, scenes and closed-loop runs."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import pipeline.sim.loop as loop
import pipeline.sim.loop_kernel as loop_kernel
from idmp.control import ComputedTorqueController, Envelope, IncrementalNNController, PDController
from idmp.control._jit import HAVE_NUMBA
from idmp.control.kernels import CompiledLaw, LawKind
from pipeline.geometry.paths import minimum_jerk
from pipeline.sim import (
    Arm,
    ArmGeometry,
    ObstacleScene,
    Placement,
    RigidBodyModel,
    WritingPlane,
    execute,
    forward,
    inverse,
    jacobian,
    joint_plan,
    nominal_model,
)
from pipeline.sim.plan_cache import PlanTermsCache
from pipeline.sim.reference import letter_like, obstacle_like
from pipeline.sim.replay import replay

GEOM = ArmGeometry.from_urdf()


@pytest.fixture(scope="module")
def client():
    c = p.connect(p.DIRECT)
    yield c
    p.disconnect(c)


def _random_configs(n, seed=0):
    """Elbow-up configurations (the IK branch) spread over the joint ranges."""
    rng = np.random.default_rng(seed)
    q = np.stack([rng.uniform(-1.2, 1.2, n), rng.uniform(-0.3, 1.2, n), rng.uniform(-2.4, -0.2, n)], 1)
    q = q[q[:, 2] - GEOM.beta < -0.05]
    return q[np.hypot(*forward(q, GEOM)[:, :2].T) > 0.03]  # off the waist axis


def test_urdf_loads_with_published_link_lengths(client):
    arm = Arm(client)
    names = [p.getJointInfo(arm.body, j, physicsClientId=client)[1].decode() for j in range(7)]
    assert names == [
        "waist",
        "shoulder",
        "elbow",
        "pen_mount",
        "pen_tip_joint",
        "crank_joint",
        "link_c_joint",
    ]
    # PHANToM Premium 1.5, Cavusoglu & Feygin 2001: l1 = 0.215 m, l2 = 0.170 m
    assert_allclose([GEOM.l1, GEOM.l2], [0.215, 0.170])
    q = np.zeros(3)
    arm.reset(q, q)
    assert_allclose(arm.tip_position(), [GEOM.l1 + GEOM.l2, 0.0, GEOM.h - GEOM.lp], atol=1e-6)


# Cavusoglu & Feygin 2001, the PHANToM 1.5's parameters (SI), with the two long-axis moments raised
# to the triangle inequality as phantom.urdf documents (be: 0.591e-4 -> 1.04e-4, df: 0.629e-4 -> 0.87e-4)
CAVUSOGLU = {
    "ma": 0.0202,
    "Iaxx": 0.4864e-4,
    "Iayy": 0.001843e-4,
    "Iazz": 0.4864e-4,
    "mc": 0.0249,
    "Icxx": 0.959e-4,
    "Icyy": 0.959e-4,
    "Iczz": 0.0051e-4,
    "mbe": 0.2359,
    "Ibexx": 11.09e-4,
    "Ibeyy": 10.06e-4,
    "Ibezz": 1.04e-4,
    "mdf": 0.1906,
    "Idfxx": 7.11e-4,
    "Idfyy": 0.87e-4,
    "Idfzz": 6.246e-4,
    "Ibaseyy": 11.87e-4,
    "l1": 0.215,
    "l2": 0.170,
    "l3": 0.0325,
    "l5": -0.0368,
    "l6": 0.0527,
}


def _cavusoglu_M_G(theta, g=9.81):
    """The published closed-form inertia matrix and gravity vector in the paper's angles."""
    k = CAVUSOGLU
    _, t2, t3 = theta
    l1, l2, l3, ma, mc = k["l1"], k["l2"], k["l3"], k["ma"], k["mc"]
    M = np.zeros((3, 3))
    M[0, 0] = (
        0.125
        * (
            4 * k["Iayy"]
            + 4 * k["Iazz"]
            + 8 * k["Ibaseyy"]
            + 4 * k["Ibeyy"]
            + 4 * k["Ibezz"]
            + 4 * k["Icyy"]
            + 4 * k["Iczz"]
            + 4 * k["Idfyy"]
            + 4 * k["Idfzz"]
            + 4 * l1**2 * ma
            + l2**2 * ma
            + l1**2 * mc
            + 4 * l3**2 * mc
        )
        + 0.125
        * (4 * k["Ibeyy"] - 4 * k["Ibezz"] + 4 * k["Icyy"] - 4 * k["Iczz"] + l1**2 * (4 * ma + mc))
        * np.cos(2 * t2)
        + 0.125
        * (4 * k["Iayy"] - 4 * k["Iazz"] + 4 * k["Idfyy"] - 4 * k["Idfzz"] - l2**2 * ma - 4 * l3**2 * mc)
        * np.cos(2 * t3)
        + l1 * (l2 * ma + l3 * mc) * np.cos(t2) * np.sin(t3)
    )
    M[1, 1] = 0.25 * (4 * (k["Ibexx"] + k["Icxx"] + l1**2 * ma) + l1**2 * mc)
    M[1, 2] = M[2, 1] = -0.5 * l1 * (l2 * ma + l3 * mc) * np.sin(t2 - t3)
    M[2, 2] = 0.25 * (4 * k["Iaxx"] + 4 * k["Idfxx"] + l2**2 * ma + 4 * l3**2 * mc)
    G = np.array(
        [
            0.0,
            0.5 * g * (2 * l1 * ma + 2 * k["l5"] * k["mbe"] + l1 * mc) * np.cos(t2),
            0.5 * g * (l2 * ma + 2 * l3 * mc - 2 * k["l6"] * k["mdf"]) * np.sin(t3),
        ]
    )
    return M, G


def test_rigid_body_model_is_the_published_phantom_model(tmp_path):
    """pybullet's folded M(q), C(q, q') q', G(q) of phantom.urdf (pen removed) equal Cavusoglu & Feygin's."""
    import xml.etree.ElementTree as ET

    from pipeline.sim.phantom_kinematics import URDF_PATH

    tree = ET.parse(URDF_PATH)
    for link in tree.getroot().iter("link"):
        if link.get("name") in ("pen", "pen_tip"):  # the retrofitted pen is not in the published model
            link.find("inertial/mass").set("value", "1e-12")
            for key in ("ixx", "iyy", "izz"):
                link.find("inertial/inertia").set(key, "1e-15")
    bare = tmp_path / "bare.urdf"
    tree.write(bare)
    model = RigidBodyModel(bare)
    # the paper's absolute angles: theta2 = shoulder, theta3 = shoulder + elbow + pi/2
    T = np.array([[1.0, 0, 0], [0, 1, 0], [0, 1, 1]])

    def published(q):
        M, G = _cavusoglu_M_G(T @ q + [0, 0, np.pi / 2])
        return T.T @ M @ T, T.T @ G

    rng = np.random.default_rng(6)
    try:
        for q in _random_configs(30, seed=4):
            M, G = published(q)
            assert_allclose(model.mass_matrix(q), M, rtol=0, atol=1e-10)
            assert_allclose(model.gravity(q), G, rtol=0, atol=1e-9)
            # Coriolis/centrifugal torque from the published M by Lagrange's equations:
            # h = M' q' - 1/2 d/dq (q'^T M q'), derivatives by central differences
            qd, eps = rng.uniform(-2, 2, 3), 1e-6
            dM = [(published(q + eps * e)[0] - published(q - eps * e)[0]) / (2 * eps) for e in np.eye(3)]
            h = sum(qd[k] * dM[k] for k in range(3)) @ qd - 0.5 * np.array([qd @ dMk @ qd for dMk in dM])
            assert_allclose(
                model.inverse_dynamics(q, qd, np.zeros(3)) - model.gravity(q), h, rtol=0, atol=1e-8
            )
    finally:
        model.close()


def test_a_urdf_without_the_loop_constraint_is_refused(tmp_path):
    import xml.etree.ElementTree as ET

    from pipeline.sim.phantom_kinematics import URDF_PATH

    tree = ET.parse(URDF_PATH)
    crank = next(j for j in tree.getroot().iter("joint") if j.get("name") == "crank_joint")
    crank.remove(crank.find("mimic"))
    broken = tmp_path / "no_mimic.urdf"
    tree.write(broken)
    client = p.connect(p.DIRECT)
    try:
        with pytest.raises(
            ValueError, match=r"no_mimic.urdf: movable joint 'crank_joint' is neither actuated"
        ):
            Arm(client, broken)
    finally:
        p.disconnect(client)


def test_the_parallelogram_closes_on_the_forearm(client, tmp_path):
    """link_c's far end lies on the forearm, l3 from the elbow, in every pose; the drawing shows it."""
    from pipeline.figures import arm as arm_figure

    arm = Arm(client)
    for q in _random_configs(10, seed=5):
        pts = arm.link_points(q)
        elbow, pen = pts["forearm"][0], pts["pen"][0]
        pin, com = pts["link_c"]
        along = (pen - elbow) / np.linalg.norm(pen - elbow)
        assert_allclose(2 * com - pin, elbow + 0.0325 * along, atol=1e-7)  # pybullet reports floats
        assert_allclose(pts["pen_tip"][0], forward(q, GEOM), atol=1e-7)
    out = tmp_path / "arm.png"
    assert arm_figure.main([str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_gear_constraints_close_the_parallelogram():
    """Under torque, the passive joints follow the loop and the arm accelerates as the folded model says."""
    client = p.connect(p.DIRECT)  # a world of its own: nothing else to touch the arm
    arm = Arm(client)
    model = RigidBodyModel()
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setTimeStep(1e-3, physicsClientId=client)
    p.setPhysicsEngineParameter(numSolverIterations=10, physicsClientId=client)
    try:
        q, qd = np.array([0.3, 0.4, -1.5]), np.array([0.5, -0.3, 0.8])
        arm.reset(q, qd)
        # without the URDF's joint friction and damping, which the folded model does not contain
        tree = list(arm.structure.tree)
        p.setJointMotorControlArray(
            arm.body, tree, p.VELOCITY_CONTROL, forces=[0.0] * len(tree), physicsClientId=client
        )
        for j in tree:
            p.changeDynamics(arm.body, j, jointDamping=0.0, physicsClientId=client)
        tau = np.array([0.002, 0.005, -0.002])
        errors = []
        for _ in range(200):
            q, qd = arm.state()
            predicted = np.linalg.solve(
                model.mass_matrix(q), tau - model.inverse_dynamics(q, qd, np.zeros(3))
            )
            arm.apply(tau)
            p.stepSimulation(physicsClientId=client)
            errors.append(np.abs((arm.state()[1] - qd) / 1e-3 - predicted).max() / np.abs(predicted).max())
        states = p.getJointStates(arm.body, list(arm.structure.tree), physicsClientId=client)
        q_tree = np.array([s[0] for s in states])
        assert_allclose(q_tree, arm.structure.S @ arm.state()[0], atol=1e-4)
        assert abs(q_tree[2] + 1.5) > 0.1  # the elbow did move
        assert np.median(errors) < 1e-3
    finally:
        model.close()
        p.disconnect(client)


@pytest.mark.parametrize("extra, moves", [(5e-4, False), (3e-3, True)])
def test_the_arm_has_the_urdfs_dry_friction(extra, moves):
    """Gravity compensated, a waist torque below the URDF's 1e-3 N m friction leaves the arm still."""
    client = p.connect(p.DIRECT)
    arm, model = Arm(client), RigidBodyModel()
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setTimeStep(1e-3, physicsClientId=client)
    try:
        q0 = np.array([0.0, 0.4, -1.5])
        arm.reset(q0, np.zeros(3))
        for _ in range(500):
            arm.apply(model.gravity(arm.state()[0]) + [extra, 0.0, 0.0])
            p.stepSimulation(physicsClientId=client)
        assert (abs(arm.state()[0][0] - q0[0]) > 1e-2) == moves
    finally:
        model.close()
        p.disconnect(client)


def test_forward_kinematics_and_jacobian_match_pybullet(client):
    arm = Arm(client)
    for q in _random_configs(20):
        arm.reset(q, np.zeros(3))
        assert_allclose(forward(q, GEOM), arm.tip_position(), atol=1e-6)
        zeros = [0.0] * len(arm.structure.tree)
        lin, _ = p.calculateJacobian(
            arm.body,
            arm.tip_link,
            [0, 0, 0],
            arm.structure.tree_positions(q),
            zeros,
            zeros,
            physicsClientId=client,
        )
        assert_allclose(jacobian(q, GEOM), np.array(lin) @ arm.structure.S, atol=1e-6)


def test_inverse_kinematics_round_trip():
    q = _random_configs(200, seed=1)
    x = forward(q, GEOM)
    assert_allclose(inverse(x, GEOM), q, atol=1e-9)
    assert_allclose(forward(inverse(x, GEOM), GEOM), x, atol=1e-12)


def test_joint_plan_derivatives_follow_the_cartesian_plan():
    t, x = letter_like(1.0, dt=1e-3)
    xw = Placement().to_world(x)
    q, qd, qdd = joint_plan(t, xw, GEOM)
    xd = np.einsum("tij,tj->ti", jacobian(q, GEOM), qd)
    assert_allclose(xd, np.gradient(xw, t, axis=0, edge_order=2), atol=1e-9)
    assert_allclose(qdd[5:-5], np.gradient(qd, t, axis=0)[5:-5], atol=2e-3 * np.abs(qdd).max())


def test_unreachable_target_is_a_value_error_before_simulation():
    t, x = obstacle_like(1, duration=1.0)
    x = x.copy()
    x[700] = [0.6, 0.0, 0.0]
    with pytest.raises(ValueError, match=r"plan sample 700 \(t = 0.700 s, task-frame point \[0.6, 0.0, "):
        execute(t, x, scene=WritingPlane(), controller=PDController(), progress=False)
    with pytest.raises(ValueError, match=r"target sample 3 at \[[^]]+\] m \(arm base frame\)"):
        inverse(np.array([[0.15, 0.0, 0.0]] * 3 + [[0.0, 0.0, 0.5]]), GEOM)


def test_nominal_model_differs_by_the_configured_error():
    q, qd = np.array([0.2, 0.5, -1.2]), np.array([0.3, -0.5, 1.0])
    true, exact, off = RigidBodyModel(), nominal_model(0.0), nominal_model(0.2, seed=3)
    try:
        assert_allclose(exact.mass_matrix(q), true.mass_matrix(q), rtol=1e-12)
        assert_allclose(exact.gravity(q), true.gravity(q), rtol=1e-12)
        rel = np.abs(off.gravity(q)[1:] / true.gravity(q)[1:] - 1)
        assert np.all(rel > 0.01) and np.all(rel < 0.75)
        # Christoffel C by polarisation: M' - 2C is skew-symmetric (Property 1) and C q' + G = ID
        h = 1e-6
        Mdot = (true.mass_matrix(q + h * qd) - true.mass_matrix(q - h * qd)) / (2 * h)
        N = Mdot - 2 * true.coriolis_matrix(q, qd)
        assert_allclose(N + N.T, 0.0, atol=1e-9)
        assert_allclose(
            true.coriolis_matrix(q, qd) @ qd + true.gravity(q),
            true.inverse_dynamics(q, qd, np.zeros(3)),
            atol=1e-12,
        )
    finally:
        for m in (true, exact, off):
            m.close()


def test_plan_terms_are_the_per_sample_terms_bit_for_bit():
    """``terms`` batches the pybullet calls of a plan; every sample's M, C, G are those of
    mass_matrix, coriolis_matrix and gravity, exactly (the scores depend on these bits)."""
    rng = np.random.default_rng(4)
    q = np.array([0.2, 0.5, -1.2]) + 0.3 * rng.standard_normal((40, 3))
    qd = rng.standard_normal((40, 3))
    q[3] = [0.0, -0.0, 0.0]  # signed zeros pass through the closure map unchanged
    qd[5] = 0.0
    model = nominal_model(0.2, seed=1)
    try:
        M, C, G = model.terms(q, qd)
        assert M.shape == (40, 3, 3) and C.shape == (40, 3, 3) and G.shape == (40, 3)
        for i in range(len(q)):
            assert_array_equal(M[i], model.mass_matrix(q[i]))
            assert_array_equal(C[i], model.coriolis_matrix(q[i], qd[i]))
            assert_array_equal(G[i], model.gravity(q[i]))
    finally:
        model.close()


def _reach(duration=1.5):
    """A short reach on the table (the pen lifts by 1 cm on the way)."""
    t = np.arange(0.0, duration + 5e-4, 1e-3)
    s = minimum_jerk(t / t[-1])
    x = np.stack([0.03 * s, 0.01 * s, 0.01 * np.sin(np.pi * s) ** 2], 1)
    return t, x


def test_closed_loop_error_decays_on_a_simple_reach():
    t, x = _reach()
    offset = np.array([0.008, -0.008, 0.008])  # inside v0 = 0.02
    r = execute(
        t, x, scene=WritingPlane(), controller=IncrementalNNController(), q0_offset=offset, progress=False
    )
    assert r.completed and not r.violated and not r.diverged
    assert_allclose(r.e[0], offset, atol=1e-12)
    # decayed by the time the pen is in the air, and again after it has touched down at the end
    for window in (slice(500, 1000), slice(-50, None)):
        assert np.all(np.abs(r.e[window]).max(axis=0) < 0.1 * np.abs(offset))
    assert r.metrics["cartesian_rmse"] < 2e-3


def test_too_tight_envelope_records_violation_and_ends_cleanly():
    t, x = _reach(1.0)
    tight = Envelope(v0=2e-5, vinf=1e-5, kappa=1.0)
    ctrl = IncrementalNNController(tight)
    for stop in (False, True):
        r = execute(
            t,
            x,
            scene=WritingPlane(),
            controller=ctrl,
            q0_offset=[1e-3, 0, 0],
            stop_on_violation=stop,
            progress=False,
        )
        assert r.violated and r.violation_time is not None and r.metrics["violations"] >= 1
        for a in (r.q, r.e, r.tau, r.x_exec, r.contact_force):
            assert np.isfinite(a).all()
        assert r.completed != stop
    # a diverging controller (negative damping) is stopped and reported, with finite logs
    r = execute(t, x, scene=WritingPlane(), controller=PDController(kp=3.0, kd=-0.5), progress=False)
    assert r.diverged and not r.completed and np.isfinite(r.q).all() and np.isfinite(r.tau).all()


def test_pen_on_the_writing_plane_feels_a_contact_force():
    t, x = letter_like(1.0)
    # a controller that tracks the 0.5 mm press depth (PD, 1-2 mm off with the model error, hovers)
    r = execute(t, x, scene=WritingPlane(), controller=IncrementalNNController(), progress=False)
    fz = r.contact_force[100:, 2]
    assert np.mean(fz > 0) > 0.9 and fz.max() < 5.0
    assert r.collisions == 0


def test_obstacle_clearance_and_collisions():
    t, x = obstacle_like(2, duration=2.0, dt=2e-3)
    r = execute(t, x, scene=ObstacleScene(n_blocks=2), controller=IncrementalNNController(), progress=False)
    assert r.collisions == 0 and 0.003 < r.min_clearance < 0.02
    # straight along the table: through the cubes
    t, x = obstacle_like(1, duration=2.0, dt=2e-3, clearance=0.0)
    x = x.copy()
    x[:, 2] = 0.005 * np.sin(np.pi * minimum_jerk(t / t[-1])) ** 2
    r = execute(t, x, scene=ObstacleScene(n_blocks=1), controller=PDController(), progress=False)
    assert r.collisions > 0 and r.min_clearance <= 0.0


def test_a_world_in_an_emptied_client_steps_as_in_a_new_one(monkeypatch):
    """open_world reuses the clients close_world emptied; a run is the same bits either way, whatever
    ran in the client before (another scene, another controller)."""
    import pipeline.sim.world as world

    monkeypatch.setattr(world, "_SPARE_CLIENTS", [])
    t, x = obstacle_like(2, duration=1.0, dt=2e-3)
    tl, xl = letter_like(0.8)

    def run():
        return execute(
            t, x, scene=ObstacleScene(n_blocks=2), controller=IncrementalNNController(), progress=False
        )

    new = run()  # in a new client (none kept yet), which it leaves emptied
    (kept,) = world._SPARE_CLIENTS
    execute(
        tl, xl, scene=WritingPlane(), controller=PDController(kp=5.0), progress=False, solver_iterations=20
    )
    again = run()
    assert world._SPARE_CLIENTS == [kept]  # every run was in the kept client
    for field in ("q", "tau", "contact_force", "clearance"):
        assert_array_equal(getattr(again, field), getattr(new, field))
    assert again.collisions == new.collisions


def test_weights_carry_over_to_the_next_skill():
    t1, x1 = obstacle_like(1, duration=1.5)
    t2, x2 = obstacle_like(2, duration=1.5)
    ctrl = IncrementalNNController()
    r1 = execute(t1, x1, scene=ObstacleScene(n_blocks=1), controller=ctrl, progress=False)
    n1, w1 = r1.network.n_centres, r1.network.weights.copy()
    assert np.abs(w1).max() > 0
    fresh = IncrementalNNController(network=r1.network.copy())
    r2 = execute(t2, x2, scene=ObstacleScene(n_blocks=2), controller=fresh, progress=False)
    assert r2.network.n_centres > n1 and r2.network.n_original == n1
    assert not r2.violated
    scratch = execute(
        t2, x2, scene=ObstacleScene(n_blocks=2), controller=IncrementalNNController(), progress=False
    )
    assert r2.metrics["first_second_rmse"] < scratch.metrics["first_second_rmse"]


@pytest.mark.parametrize("case", ["letter", "obstacle"])
def test_incremental_nn_beats_pd_and_computed_torque_with_model_error(case):
    if case == "letter":
        (t, x), scene = letter_like(1.5), WritingPlane
    else:
        (t, x), scene = obstacle_like(1, duration=2.0), ObstacleScene
    runs = {
        c.name: execute(t, x, scene=scene(), controller=c, model_error=0.2, progress=False)
        for c in (PDController(), ComputedTorqueController(), IncrementalNNController())
    }
    nn = runs["incremental_nn"]
    assert nn.completed and not nn.violated and nn.metrics["violations"] == 0
    assert nn.metrics["cartesian_rmse"] < 0.5 * min(
        runs["pd"].metrics["cartesian_rmse"], runs["computed_torque"].metrics["cartesian_rmse"]
    )


class _UnfusedNN(IncrementalNNController):
    def compiled_law(self):
        return None  # execute calls torque() at every step


class _UnfusedPD(PDController):
    def compiled_law(self):
        return None


class _UnfusedCT(ComputedTorqueController):
    def compiled_law(self):
        return None


_LOGGED = ("t", "x_exec", "q", "e", "tau", "contact_force", "clearance", "lower", "upper")


@pytest.mark.parametrize(
    "case, fused, unfused, options",
    [
        ("letter", IncrementalNNController, _UnfusedNN, {"q0_offset": [0.01, -0.01, 0.01], "tau_max": 0.15}),
        ("obstacle", IncrementalNNController, _UnfusedNN, {}),
        ("letter", PDController, _UnfusedPD, {"tau_max": 0.1}),
        (
            "letter",
            lambda: PDController(kp=3.0, kd=-0.5),
            lambda: _UnfusedPD(kp=3.0, kd=-0.5),
            {},
        ),  # diverges
        ("letter", lambda: PDController(kp=0.3), lambda: _UnfusedPD(kp=0.3), {"stop_on_violation": True}),
        # computed torque: contact and saturation, an obstacle, diverged, stopped early
        ("letter", ComputedTorqueController, _UnfusedCT, {"q0_offset": [0.01, -0.01, 0.01], "tau_max": 0.1}),
        ("obstacle", ComputedTorqueController, _UnfusedCT, {"q0_offset": [0.01, -0.01, 0.01]}),
        ("letter", lambda: ComputedTorqueController(kd=-30.0), lambda: _UnfusedCT(kd=-30.0), {}),
        (
            "letter",
            lambda: ComputedTorqueController(kp=20.0, kd=[2.0, 3.0, 4.0]),
            lambda: _UnfusedCT(kp=20.0, kd=[2.0, 3.0, 4.0]),
            {"stop_on_violation": True},
        ),
    ],
)
def test_the_fused_loop_logs_what_the_per_step_torque_loop_logs(case, fused, unfused, options, monkeypatch):
    """One compiled call per step (force estimate, law, saturation, log, checks) changes nothing: the
    run equals, bit for bit, the loop around ``torque()`` -- saturated, stopped early, diverged."""
    calls = []
    fused_loop = loop._fused_loop
    monkeypatch.setattr(loop, "_fused_loop", lambda *a, **k: calls.append(1) or fused_loop(*a, **k))
    (t, x), scene = (
        (letter_like(0.8), WritingPlane)
        if case == "letter"
        else (obstacle_like(1, duration=1.0), ObstacleScene)
    )
    a = execute(t, x, scene=scene(), controller=fused(), progress=False, **options)
    b = execute(t, x, scene=scene(), controller=unfused(), progress=False, **options)
    assert calls == ([1] if HAVE_NUMBA else [])  # without numba both run the torque() loop
    for name in _LOGGED:
        assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    for name in ("completed", "diverged", "violated", "violation_time", "collisions", "min_clearance"):
        assert getattr(a, name) == getattr(b, name), name
    assert a.metrics.keys() == b.metrics.keys()
    assert all(repr(a.metrics[m]) == repr(b.metrics[m]) for m in a.metrics)
    if a.network is not None:
        assert_array_equal(a.network.weights, b.network.weights)
    assert a.completed or a.diverged or options.get("stop_on_violation")


class _DelegatingModel:
    """A nominal model that is not a RigidBodyModel: the loop cannot make its inverse dynamics' call."""

    def __init__(self, model):
        self.inner = model

    def inverse_dynamics(self, q, qd, qdd):
        return self.inner.inverse_dynamics(q, qd, qdd)

    def terms(self, q, qd):
        return self.inner.terms(q, qd)


def test_computed_torque_is_fused_on_a_pybullet_model_only(monkeypatch):
    """The loop calls the nominal model's inverse dynamics itself only for a RigidBodyModel (bare or
    in a PlanTermsCache, as the pipeline passes it); for any other model it calls ``torque()``, and
    the runs agree bit for bit."""
    calls = []
    fused_loop = loop._fused_loop
    monkeypatch.setattr(loop, "_fused_loop", lambda *a, **k: calls.append(1) or fused_loop(*a, **k))
    t, x = letter_like(0.5)
    model = nominal_model()
    try:
        cached = PlanTermsCache(model)
        assert loop._pybullet_model(cached) is model and loop._pybullet_model(model) is model
        assert loop._pybullet_model(_DelegatingModel(model)) is None
        a = execute(
            t, x, scene=WritingPlane(), controller=ComputedTorqueController(), model=cached, progress=False
        )
        assert calls == ([1] if HAVE_NUMBA else [])
        b = execute(
            t,
            x,
            scene=WritingPlane(),
            controller=ComputedTorqueController(),
            model=_DelegatingModel(model),
            progress=False,
        )
        assert calls == ([1] if HAVE_NUMBA else [])
    finally:
        model.close()
    assert loop._pybullet_model(model) is None  # a closed client
    assert a.completed and np.abs(a.contact_force).max() > 0
    for name in ("q", "tau", "contact_force"):
        assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.mark.skipif(not HAVE_NUMBA, reason="the claim is about the compiled kernels")
def test_the_closure_products_are_numpys_bit_for_bit():
    """The computed-torque kernels' products with ``S`` (summed onto 0.0 in index order) equal the
    nominal model's ``S q`` (tree_positions) and ``S^T tau`` (numpy, BLAS) for this arm's ``S``, over
    values of every magnitude."""
    model = nominal_model()
    try:
        st = model.structure
    finally:
        model.close()
    S = st.S
    T = 2
    R = loop_kernel.run_table(np.zeros((T, 3)), np.full((T, 3), -1.0), np.ones((T, 3)))
    X = loop_kernel.run_constants(1.0, GEOM, np.inf, 0.5, 1_000_000, False)  # no saturation
    ct = CompiledLaw(LawKind.ct, (np.zeros((T, 9)), np.zeros(6)))
    packed = F, _, V, _ = loop_kernel.pack_run(ct, R, X, S)
    fold = loop_kernel.fused_fold(packed)
    tree = loop_kernel._tree
    S_flat = np.ascontiguousarray(S.ravel())
    rng = np.random.default_rng(3)
    for _ in range(5000):
        x = rng.normal(size=6) * 10.0 ** rng.integers(-12, 12, size=6)
        q, qd = x[:3], x[3:]  # views of one array, as Arm.state returns them
        assert tree(S_flat, *q.tolist()) == tuple(st.tree_positions(q))
        assert tree(S_flat, *qd.tolist()) == tuple(st.tree_velocities(qd))
        t = (rng.normal(size=5) * 10.0 ** rng.integers(-12, 12, size=5)).tolist()
        tau, _ = fold(1, *t, F, V)
        assert tau == tuple((S.T @ np.array(t) - np.zeros(3)).tolist())


def test_replaying_a_runs_torques_retraces_it_bit_for_bit():
    """The bare stepping the benchmark sets the loop against is the run's own motion: pybullet is
    deterministic, and the loop's state and contact reads change nothing in it."""
    t, x = letter_like(0.8)
    offset = np.array([0.004, -0.004, 0.004])
    r = execute(
        t, x, scene=WritingPlane(), controller=IncrementalNNController(), q0_offset=offset, progress=False
    )
    rp = replay(t, x, WritingPlane(), r.tau, q0_offset=offset, record=True)
    assert_array_equal(rp.q, r.q)
    assert rp.rtf > 0
