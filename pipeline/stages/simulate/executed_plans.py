"""The plans of stage ``simulate`` as they are executed: each trajectory, its scene and placement, its
commanded joint plan and the nominal model's terms along it, the torque it asks for (refused, or slowed
down with ``sim.time_scaling``), and the controller settings fitted to it (``controller.pen_bound``)."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from idmp.control import Envelope, NNGains, fit_envelope
from pipeline.config import ControllerConfig, SimConfig
from pipeline.contracts.stage import StageContext
from pipeline.runtime.errors import DataError
from pipeline.sim import ArmGeometry, ObstacleScene, Placement, WritingPlane, inverse
from pipeline.sim.arm import nominal_model
from pipeline.sim.phantom_kinematics import UnreachableError, jacobian
from pipeline.sim.plan_cache import PlanTermsCache, Terms, plan_key
from pipeline.sim.time_scaling import TorqueDemand, nominal_torque, stretched_times, torque_demand
from pipeline.sim.world import CommandedPlan, commanded_plan


class UnreachableTargetError(DataError):
    """A planned point outside the arm's reachable workspace (found before any simulation)."""


class TooFastError(DataError):
    """A plan whose nominal torque exceeds the budget, refused before any simulation."""


@dataclass
class Trajectory:
    """One planned pen-tip path (task frame, metres) to execute."""

    case: str
    skill: str
    t: np.ndarray
    x: np.ndarray
    goal: np.ndarray
    n_blocks: int | None
    target_index: int | None = None


def make_scene(traj: Trajectory, sim: SimConfig) -> WritingPlane | ObstacleScene:
    # press_depth null: the scene's own default
    contact = {k: v for k, v in dataclasses.asdict(sim.contact).items() if v is not None}
    if traj.n_blocks is None:
        return WritingPlane(**contact)
    return ObstacleScene(n_blocks=traj.n_blocks, **contact)


def make_placement(sim: SimConfig) -> Placement:
    p = sim.placement
    return Placement(tuple(p.translation), p.yaw, p.scale)


def check_reachable(trajs: list[Trajectory], sim: SimConfig) -> None:
    """Every planned point in reach, or an error naming case, sample, time and point -- before any
    simulation."""
    geom, placement = ArmGeometry.from_urdf(), make_placement(sim)
    for traj in trajs:
        x_cmd = make_scene(traj, sim).command(traj.x)
        try:
            inverse(placement.to_world(x_cmd), geom)
        except UnreachableError as err:
            i = err.index
            raise UnreachableTargetError(
                f"simulate: case {traj.case!r}: plan sample {i} "
                f"(t = {traj.t[i] - traj.t[0]:.3f} s, task-frame "
                f"point {np.round(x_cmd[i], 5).tolist()} m) is outside the arm's reachable workspace with "
                f"sim.placement translation={list(placement.translation)} yaw={placement.yaw:.4f} "
                f"scale={placement.scale}: {err}"
            ) from None


@functools.cache
def geometry() -> ArmGeometry:
    return ArmGeometry.from_urdf()


@functools.cache
def nominal(model_error: float, model_seed: int) -> PlanTermsCache:
    """The nominal model of this process, kept open for the process's life: building one (a pybullet
    world) per group would cost more than many runs; its plan terms are reused bit for bit."""
    return PlanTermsCache(nominal_model(model_error, model_seed))


def commanded(ctx: StageContext, traj: Trajectory) -> CommandedPlan:
    """The trajectory's plan as every run of it commands it (the same in each scene built for it)."""
    sim = ctx.cfg.sim
    return commanded_plan(traj.t, traj.x, make_scene(traj, sim), make_placement(sim), sim.dt, geometry())


@dataclass
class FittedPlan:
    """A trajectory as it will be executed (slowed down where ``sim.time_scaling`` had to), its
    nominal model terms, the torque it asks for, and the controller settings it is executed with (the
    envelope fitted to it with ``controller.pen_bound``)."""

    traj: Trajectory
    key: bytes
    terms: Terms
    demand: TorqueDemand
    scale: float
    controller: ControllerConfig


def _terms_and_demand(
    ctx: StageContext, traj: Trajectory
) -> tuple[CommandedPlan, bytes, Terms, TorqueDemand]:
    sim = ctx.cfg.sim
    cp = commanded(ctx, traj)
    terms = nominal(sim.model_error, sim.model_seed).terms(cp.q, cp.qd)
    M, C, G = terms
    demand = torque_demand(cp.t, M, C, G, cp.qd, cp.qdd, sim.torque_budget * sim.tau_max)
    return cp, plan_key(cp.q, cp.qd), terms, demand


def fitted_controller(
    controller: ControllerConfig, sim: SimConfig, cp: CommandedPlan, terms: Terms
) -> ControllerConfig:
    """``controller`` with its envelope, barrier gain and adaptation gain fitted to the plan
    (``controller.pen_bound``; :func:`idmp.control.fit_envelope`), or as it is without a bound."""
    if controller.pen_bound is None:
        return controller
    tau, _ = nominal_torque(*terms, cp.qd, cp.qdd)
    envelope, gains = fit_envelope(
        jacobian(cp.q, geometry()),
        tau,
        # the bound holds in the task frame, where the plan and its scores are: scale times that on the arm
        controller.pen_bound * make_placement(sim).scale,
        model_error=sim.model_error,
        envelope=Envelope(**dataclasses.asdict(controller.envelope)),
        gains=NNGains(**{k: v for k, v in dataclasses.asdict(controller.nn).items() if k != "n_lattice"}),
        initial_error=np.asarray(sim.q0_offset),
        qd=cp.qd,
        qdd=cp.qdd,
    )
    fields = {f.name for f in dataclasses.fields(controller.envelope)}
    fitted_env = dataclasses.replace(
        controller.envelope, **{k: v for k, v in dataclasses.asdict(envelope).items() if k in fields}
    )
    nn = dataclasses.replace(controller.nn, k_b=gains.k_b, gamma=gains.gamma)
    return dataclasses.replace(controller, envelope=fitted_env, nn=nn)


def fit_plan(ctx: StageContext, traj: Trajectory) -> FittedPlan:
    """The nominal model's terms along a trajectory's commanded joint plan (what the controllers'
    ``prepare`` asks the model for), computed once for every process that executes it, its torque
    demand, and the controller fitted to it; with ``sim.time_scaling``, a plan above the budget is
    stretched (rounded up to 1 %) first."""
    sim = ctx.cfg.sim
    cp, key, terms, demand = _terms_and_demand(ctx, traj)
    scale = 1.0
    if not demand.within and sim.time_scaling and np.isfinite(demand.scale):
        scale = float(np.ceil(demand.scale * 100.0) / 100.0)
        traj = dataclasses.replace(traj, t=stretched_times(traj.t, scale))
        cp, key, terms, demand = _terms_and_demand(ctx, traj)
    return FittedPlan(traj, key, terms, demand, scale, fitted_controller(ctx.cfg.controller, sim, cp, terms))


def check_torques(plans: list[FittedPlan], sim: SimConfig) -> None:
    """Every plan within the torque budget as it will be executed, or an error saying which is too fast,
    where, and by how much -- before any simulation."""
    for fp in plans:
        d = fp.demand
        if d.within:
            continue
        duration = float(fp.traj.t[-1] - fp.traj.t[0])
        where = (
            f"simulate: case {fp.traj.case!r}: the plan needs {d.peak:.3g} N m at joint {d.joint} "
            f"(t = {d.time:.3f} s), above sim.torque_budget x sim.tau_max = {sim.torque_budget:g} x "
            f"{sim.tau_max:g} = {d.budget:.3g} N m"
        )
        if not np.isfinite(d.scale):
            raise TooFastError(
                f"{where}; gravity alone exceeds the budget there, so no slower execution can follow it: "
                "raise sim.tau_max or sim.torque_budget, or move the task (sim.placement)"
            )
        raise TooFastError(
            f"{where}: it is {d.scale:.2f} times too fast (its {duration:.2f} s would need "
            f"{d.scale * duration:.2f} s); set sim.time_scaling=true to execute it that much slower, "
            "or raise sim.tau_max"
        )
