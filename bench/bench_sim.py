"""Simulation benchmark: real-time factor of the 1 kHz loop, and the controllers compared.

Prints
1. pybullet's bare stepping speed for the arm (loop closed by its gear constraints, dry joint
   friction): with zero torque (the arm swings away under gravity: alone, and in the writing scene,
   where its pen leaves the plane within ~50 ms), and held at rest with its pen pressed on the plane
   (a constant torque, commanded every step as torque control needs, one command per step);
2. the real-time factor (simulated s per wall s) of ``execute``'s loop with the incremental adaptive NN
   controller carrying a network of a few hundred centres (grown over several skills), set against
   bare stepping of the same arm held with its pen on the plane as in 1., measured in this process
   just before each run: that ratio is the target (>= 0.6, PASS/FAIL); beside it the ratios to
   zero-torque stepping of the arm in the scene (swinging, no contact), to bare stepping along the
   run's own motion in its scene (its torques replayed open loop, :mod:`pipeline.sim.replay`), and the
   ratio that the loop's pybullet calls alone (no controller) reach, the ceiling of any controller;
3. with a 20 % nominal-model error, on a letter-like and an obstacle-like path: Cartesian RMSE, worst
   joint error as a fraction of the envelope, envelope violations, for pd, computed_torque,
   adaptive_nn (fixed lattice) and incremental_nn;
4. the first-second tracking error of a new skill with and without the weights of the previous one.

Run: ``.venv/bin/python bench/bench_sim.py`` (under a minute on two cores; ``--sweep`` adds every
obstacle target and height and a few letters under three model-error seeds, a few minutes more).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pybullet as p
from threadpoolctl import threadpool_limits

from idmp.control import (
    AdaptiveNNController,
    ComputedTorqueController,
    IncrementalNNController,
    IncrementalRBF,
    NNGains,
    PDController,
)
from idmp.control._jit import HAVE_NUMBA
from pipeline.sim import (
    Arm,
    ArmGeometry,
    ObstacleScene,
    Placement,
    WritingPlane,
    execute,
    inverse,
    joint_plan,
)
from pipeline.sim.arm import GRAVITY, RigidBodyModel
from pipeline.sim.execute import resample
from pipeline.sim.phantom_kinematics import jacobian
from pipeline.sim.reference import letter_like, obstacle_like
from pipeline.sim.replay import replay
from pipeline.sim.scenes import TARGETS
from pipeline.sim.world import commanded_plan, open_world

TARGET_RATIO = 0.6  # loop RTF / bare-stepping RTF of the same arm, incremental_nn with ~300 centres


PRESS = 1.0  # N: the held arm's pen pressed on the plane, about what writing presses


def bare_rtf(with_plane: bool, steps: int = 5000, dt: float = 1e-3, hold: bool = False) -> float:
    """Simulated seconds per wall second of bare stepping of the arm, with ``with_plane`` in the
    writing scene; with ``hold`` held at rest there, its pen pressed ``PRESS`` on the plane.

    The arm is :class:`pipeline.sim.Arm`: the parallelogram's loop closed by its gear constraints, the
    joints' dry friction in their motors, as ``execute`` steps it.  Without ``hold`` each step is one
    ``stepSimulation`` at zero torque: gravity swings the arm away from its start with the pen on the
    plane (the pen leaves it within ~50 ms) and between its joint limits, so nothing touches.  With
    ``hold`` each step is one torque command (pybullet clears torques after every step) and one
    ``stepSimulation``: the true model's ``G(q0)`` plus ``J(q0)^T (0, 0, -PRESS)`` keep the arm at
    rest with the pen in contact, as it is while writing.
    """
    geom = ArmGeometry.from_urdf()
    client = p.connect(p.DIRECT)
    try:
        p.setGravity(*GRAVITY, physicsClientId=client)
        p.setTimeStep(dt, physicsClientId=client)
        p.setPhysicsEngineParameter(numSolverIterations=10, physicsClientId=client)
        arm = Arm(client)
        scene = WritingPlane()
        if with_plane or hold:
            scene.build(client, arm.body, arm.tip_link, geom.tip_radius, Placement())
        q0 = inverse(Placement().to_world(np.array([0.02, 0.02, -5e-4])), geom)
        body, joints, mode, unused = arm.body, tuple(arm.joints), p.TORQUE_CONTROL, (0.0,) * 3
        command, step = p.setJointMotorControlArray, p.stepSimulation
        tau = unused
        if hold:
            model = RigidBodyModel()  # the true arm's own URDF
            try:
                tau = tuple(
                    (model.gravity(q0) + jacobian(q0, geom).T @ np.array([0.0, 0.0, -PRESS])).tolist()
                )
            finally:
                model.close()
        arm.reset(q0, np.zeros(3))
        t0 = time.perf_counter()
        if hold:
            for _ in range(steps):
                command(body, joints, mode, unused, unused, tau, unused, unused, client)
                step(client)
        else:
            for _ in range(steps):
                step(client)
        wall = time.perf_counter() - t0
        if hold:  # the reference is what it says: at rest, the pen pressing on the plane
            moved = float(np.max(np.abs(arm.state()[0] - q0)))
            fz = scene.tip_force()[2]
            if not (moved < 1e-2 and 0.5 * PRESS < fz < 2.0 * PRESS):
                raise RuntimeError(f"the held arm is not at rest on the plane: moved {moved} rad, F_z {fz} N")
        return steps * dt / wall
    finally:
        p.disconnect(client)


def pybullet_calls_rtf(
    t: np.ndarray, x: np.ndarray, scene: WritingPlane, tau: np.ndarray, check_every: int = 10
) -> float:
    """RTF of the loop's pybullet calls alone, with a run's torques and no controller: per step the
    state read, the contact query in the band, the torque command, the step; every ``check_every``
    steps the collision (and clearance) queries.  No controller can make the loop faster than this."""
    geom, placement = ArmGeometry.from_urdf(), Placement()
    cp = commanded_plan(t, x, scene, placement, 1e-3, geom)
    client, arm = open_world(scene, placement, 1e-3, 10, geom, cp.q[0], cp.qd[0])
    try:
        body, joints, mode = arm.body, tuple(arm.joints), p.TORQUE_CONTROL
        read, command, step = p.getJointStates, p.setJointMotorControlArray, p.stepSimulation
        contacts, (pen, table, tip, _, _) = p.getContactPoints, scene.tip_contact_query()
        unused, in_band = (0.0,) * 3, scene.contact_mask(cp.x_cmd).tolist()
        torques = [tuple(r) for r in np.asarray(tau).tolist()]
        obstacle = scene.obstacle is not None
        t0 = time.perf_counter()
        for k, tk in enumerate(torques):
            (q0, v0, _, _), (q1, v1, _, _), (q2, v2, _, _) = read(body, joints, client)
            if in_band[k]:
                contacts(pen, table, tip, -1, client)  # the loop's kernel sums the force
            command(body, joints, mode, unused, unused, tk, unused, unused, client)
            step(client)
            if k % check_every == 0:
                scene.collisions()
                if obstacle:
                    scene.clearance()
        return len(torques) * 1e-3 / (time.perf_counter() - t0)
    finally:
        p.disconnect(client)


def loop_vs_bare(net: IncrementalRBF, gains: NNGains, repeats: int, model_error: float) -> None:
    """Section 2: the loop's RTF against bare stepping of the same arm, interleaved run by run."""
    print(
        f"2. execute()'s loop, incremental_nn with {net.n_centres} centres, 1 kHz, {repeats} runs per path, "
        "each right after a bare-stepping\n   measurement in this process; medians [min..max] over the "
        "runs; ratio = the run's loop RTF / that bare RTF"
    )
    print(
        f"   {'path':8s} | {'loop RTF':>18s} {'us/step':>7s} {'CPU RTF':>7s} | {'bare, held':>10s} "
        f"{'ratio':>16s} | {'zero torque':>11s} {'ratio':>5s} | {'same motion':>11s} {'ratio':>5s} | "
        f"{'pybullet calls alone':>20s} {'ratio':>5s}"
    )
    verdicts = []
    for name, (tc, xc), scene in (
        ("letter", letter_like(2.0), WritingPlane),
        ("obstacle", obstacle_like(1), lambda: ObstacleScene(n_blocks=1)),
    ):
        rows = []
        for _ in range(repeats):
            held = bare_rtf(True, steps=2000, hold=True)  # the arm held, pen on the plane, of section 1
            free = bare_rtf(True, steps=2000)  # the same scene at zero torque: swinging, no contact
            ctrl = IncrementalNNController(gains=gains, network=net.copy())
            r = execute(tc, xc, scene=scene(), controller=ctrl, progress=False, model_error=model_error)
            motion = replay(tc, xc, scene(), r.tau).rtf
            calls = pybullet_calls_rtf(tc, xc, scene(), r.tau)
            rows.append(
                (r.rtf, r.cpu_rtf, held, r.rtf / held, free, r.rtf / free, motion, r.rtf / motion, calls)
            )
            rows[-1] += (calls / held,)
        a = np.array(rows)
        m, lo, hi = np.median(a, axis=0), a.min(axis=0), a.max(axis=0)
        verdict = "PASS" if m[3] >= TARGET_RATIO else "FAIL"
        verdicts.append(f"{name} {m[3]:.2f} {verdict}")
        print(
            f"   {name:8s} | {m[0]:5.1f} [{lo[0]:4.1f}..{hi[0]:4.1f}] {1e3 / m[0]:7.1f} {m[1]:7.1f} | "
            f"{m[2]:10.1f} {m[3]:4.2f} [{lo[3]:.2f}..{hi[3]:.2f}] | {m[4]:11.1f} {m[5]:5.2f} | "
            f"{m[6]:11.1f} {m[7]:5.2f} | {m[8]:20.1f} {m[9]:5.2f}"
        )
    print(
        "   bare, held: the arm held at rest with its pen pressed on the plane (section 1); zero torque: "
        "the arm\n   in the scene swinging, pen off the plane (stepSimulation alone); same motion: the "
        "run's torques\n   replayed open loop (command + step); pybullet calls alone: the loop's calls "
        "with those torques and no\n   controller, the ceiling of any controller (its ratio to bare, held)\n"
        f"   target: loop RTF >= {TARGET_RATIO} x bare stepping, held on the plane: {', '.join(verdicts)}"
    )


def grown_network(min_centres: int, gains: NNGains, placement: Placement) -> IncrementalRBF:
    """A network grown along the obstacle skills (9 targets x 3 heights) and letter variants."""
    geom = ArmGeometry.from_urdf()
    net = IncrementalRBF(gains.widths, 3, gains.add_radius)
    paths = [obstacle_like(h, tg) for h in (1, 2, 3) for tg in TARGETS]
    paths += [letter_like(2.0, size=s, skew=k) for s in (0.03, 0.04, 0.05) for k in (0.0, 0.5, 1.0)]
    for t, x in paths:
        tt, xx, xd, xdd = resample(t, x, 1e-3)
        q, qd, _ = joint_plan(
            tt,
            placement.to_world(xx),
            geom,
            xd=placement.vector_to_world(xd),
            xdd=placement.vector_to_world(xdd),
        )
        net.extend(np.hstack([q, qd]))
        if net.n_centres >= min_centres:
            break
    return net


def controllers() -> dict[str, callable]:
    return {
        "pd": PDController,
        "computed_torque": ComputedTorqueController,
        "adaptive_nn": AdaptiveNNController,
        "incremental_nn": IncrementalNNController,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model-error", type=float, default=0.2)
    ap.add_argument("--repeats", type=int, default=5, help="timed runs for the RTF (median)")
    ap.add_argument(
        "--sweep", action="store_true", help="also sweep all obstacle targets/heights and letters"
    )
    args = ap.parse_args()
    placement = Placement()

    print(f"numba: {'yes' if HAVE_NUMBA else 'no (numpy fallback)'}")
    print("1. pybullet bare stepping at 1 kHz (RTF = simulated s / wall s)")
    print(f"   zero torque, arm alone (swings between its joint limits)          {bare_rtf(False):7.1f}")
    print(f"   zero torque, writing scene (the pen leaves the plane in ~50 ms)   {bare_rtf(True):7.1f}")
    print(f"   held at rest, pen pressed {PRESS:.0f} N on the plane (+ a torque command)   ", end="")
    print(f"{bare_rtf(True, hold=True):7.1f}")

    gains = NNGains()
    net = grown_network(300, gains, placement)
    loop_vs_bare(net, gains, args.repeats, args.model_error)

    print(f"3. tracking with {args.model_error:.0%} nominal-model error")
    print(
        f"   {'path':9s} {'controller':16s} {'RMSE mm':>8s} {'max|e|/bound':>12s} {'violations':>10s} "
        f"{'viol. s':>7s} {'RTF':>6s}"
    )
    cases = {
        "letter": (letter_like(2.0), WritingPlane),
        "obstacle": (obstacle_like(1), lambda: ObstacleScene(n_blocks=1)),
    }
    for name, ((tc, xc), scene) in cases.items():
        for cname, make in controllers().items():
            r = execute(
                tc, xc, scene=scene(), controller=make(), progress=False, model_error=args.model_error
            )
            bound = np.where(r.e > 0, r.upper, -r.lower)
            m = r.metrics
            print(
                f"   {name:9s} {cname:16s} {m['cartesian_rmse'] * 1e3:8.3f} "
                f"{np.max(np.abs(r.e) / bound):12.2f} {int(m['violations']):10d} "
                f"{m['violation_duration']:7.3f} {r.rtf:6.1f}"
            )

    print("4. first-second Cartesian RMSE of the next skill (mm), incremental_nn")
    sequences = {
        "letter a -> letter b": [
            (letter_like(2.0), WritingPlane),
            (letter_like(2.0, size=0.045, skew=0.8), WritingPlane),
        ],
        "obstacle 1 -> 2 blocks": [
            (obstacle_like(1), lambda: ObstacleScene(n_blocks=1)),
            (obstacle_like(2), lambda: ObstacleScene(n_blocks=2)),
        ],
        "obstacle 2 -> 3 blocks": [
            (obstacle_like(2), lambda: ObstacleScene(n_blocks=2)),
            (obstacle_like(3), lambda: ObstacleScene(n_blocks=3)),
        ],
        "obstacle 1 -> 2, pressed": [  # pen pressed 0.5 mm at start/target: lift-off dominates
            (obstacle_like(1), lambda: ObstacleScene(n_blocks=1, press_depth=5e-4)),
            (obstacle_like(2), lambda: ObstacleScene(n_blocks=2, press_depth=5e-4)),
        ],
    }
    print(f"   {'sequence':26s} {'reuse':>8s} {'scratch':>8s} {'centres':>12s} {'viol.':>6s}")
    for name, ((p1, s1), (p2, s2)) in sequences.items():
        first = execute(
            *p1,
            scene=s1(),
            controller=IncrementalNNController(),
            progress=False,
            model_error=args.model_error,
        )
        n_first = first.network.n_centres
        reuse = execute(
            *p2,
            scene=s2(),
            controller=IncrementalNNController(network=first.network),
            progress=False,
            model_error=args.model_error,
        )
        scratch = execute(
            *p2,
            scene=s2(),
            controller=IncrementalNNController(),
            progress=False,
            model_error=args.model_error,
        )
        print(
            f"   {name:26s} {reuse.metrics['first_second_rmse'] * 1e3:8.4f} "
            f"{scratch.metrics['first_second_rmse'] * 1e3:8.4f} "
            f"{n_first:5d}->{reuse.network.n_centres:<5d} "
            f"{int(reuse.metrics['violations'] + scratch.metrics['violations']):6d}"
        )

    if args.sweep:
        sweep(args.model_error)


def sweep(model_error: float) -> None:
    """Envelope check of incremental_nn on every obstacle target and height, letters, model seeds."""
    print(f"5. sweep, incremental_nn, {model_error:.0%} model error: worst max|e|/bound, violations")
    worst, violations, runs, rmse = 0.0, 0, 0, []
    cases = [
        (obstacle_like(h, tg), lambda h=h: ObstacleScene(n_blocks=h), 0) for h in (1, 2, 3) for tg in TARGETS
    ]
    cases += [
        (letter_like(d, size=s, skew=k), WritingPlane, seed)
        for d in (1.5, 2.5)
        for s, k in ((0.03, 0.0), (0.05, 1.0))
        for seed in (0, 1, 2)
    ]
    for (t, x), scene, seed in cases:
        r = execute(
            t,
            x,
            scene=scene(),
            controller=IncrementalNNController(),
            progress=False,
            model_error=model_error,
            model_seed=seed,
        )
        bound = np.where(r.e > 0, r.upper, -r.lower)
        worst = max(worst, float(np.max(np.abs(r.e) / bound)))
        violations += int(r.metrics["violations"])
        rmse.append(r.metrics["cartesian_rmse"])
        runs += 1
    print(
        f"   {runs} runs: worst max|e|/bound {worst:.2f}, violations {violations}, "
        f"Cartesian RMSE median {np.median(rmse) * 1e3:.3f} mm, max {np.max(rmse) * 1e3:.3f} mm"
    )


if __name__ == "__main__":
    # BLAS single-threaded, as the pipeline runs (conf `threads: 1`): idle OpenBLAS workers would
    # otherwise spin on a second core for ~0.1 s after the plan's set-up, inside the timed loop
    with threadpool_limits(limits=1, user_api="blas"):
        main()
