"""Typed schema of the pipeline's configuration, registered in Hydra's ConfigStore.

Every key of the method is a field here, checked when Hydra composes the configuration: a misspelt
key (``dmp.n_kernal=5``) or a wrong type (``dmp.n_kernels=abc``) is refused by Hydra with its own
message, before any stage runs.  The choices are the library's enums and the method's defaults the
library's own (:func:`library_default`), so neither is written twice; ``conf/`` holds the groups and
the experiment presets, which override them.

``conf/config.yaml`` lists ``pipeline_schema`` first in its defaults, so the YAML groups are merged
onto the typed nodes.  DVC composes ``conf/`` itself (``dvc exp run -S``); it finds this schema
through ``hydra_plugins/idmp_pipeline``, which Hydra imports on start-up.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from hydra.core.config_store import ConfigStore

import idmp
from idmp.control import (
    AdaptiveNNController,
    ComputedTorqueController,
    Envelope,
    IncrementalRBF,
    NNGains,
    PDController,
)
from pipeline.contracts.plan import Kind
from pipeline.contracts.runs import Controller
from pipeline.geometry.scene_kind import SceneKind
from pipeline.logs.haptic_log import Topics
from pipeline.logs.modes import OnTruncated, StampSource
from pipeline.logs.shapes import parse_field
from pipeline.processing.preprocess import AlignParams
from pipeline.robots.haptic_devices import DEVICES
from pipeline.runtime.ranges import (
    Rule,
    at_least,
    each,
    finite,
    integer,
    interval,
    library,
    one_of,
    optional,
    or_value,
    positive,
    ranged,
    rule_metadata,
    values_of,
)
from pipeline.runtime.rundir import register_resolvers
from pipeline.sim import Placement, WritingPlane, execute
from pipeline.sim.placement import Anchor
from pipeline.sim.scoring import run_metrics


def library_default(owner: Any, name: str) -> Any:
    """The library's default of a parameter: a field of a dataclass or a keyword of a constructor.

    The method's defaults are defined once, in :mod:`idmp`; the schema below reads them from there.
    """
    if dataclasses.is_dataclass(owner):
        (f,) = [f for f in dataclasses.fields(owner) if f.name == name]
        return f.default_factory() if f.default is dataclasses.MISSING else f.default
    return inspect.signature(owner).parameters[name].default


def default(owner: Any, name: str, convert: Any = None, rule: Rule | None = None) -> Any:
    """A schema field whose default is the library's (``convert`` turns an array default into a list),
    with the range ``rule`` (:mod:`pipeline.runtime.ranges`) if it has one."""
    return field(
        default_factory=lambda: (convert or (lambda v: v))(library_default(owner, name)),
        metadata=rule_metadata(rule),
    )


def library_rule(owner: Callable[..., object], name: str, bad: Any) -> Rule:
    """The range the library checks for keyword ``name`` of ``owner``: the rule calls ``owner(name=value)``
    and refuses what the library refuses, in the library's words (``bad``: a value it refuses)."""
    return library(lambda value: owner(**{name: value}), bad=bad)


def sized(
    owner: Callable[..., object], name: str, bad: Any, check: Callable[..., object] | None = None
) -> Any:
    """A :func:`checked` field that also takes ``auto``: the size rule of :mod:`idmp.sizing`, applied
    to each demonstration by the stage that builds the model."""
    return default(owner, name, rule=or_value(idmp.sizing.AUTO, library_rule(check or owner, name, bad)))


def checked(
    owner: Callable[..., object],
    name: str,
    bad: Any,
    convert: Any = None,
    check: Callable[..., object] | None = None,
) -> Any:
    """A schema field whose default and range are both the library's (:func:`default`,
    :func:`library_rule`); ``check`` replaces ``owner`` in the rule when ``owner`` needs more arguments."""
    return default(owner, name, convert, library_rule(check or owner, name, bad))


@functools.cache
def _fitted_dmp() -> idmp.DMP:
    """The smallest fitted DMP: :class:`idmp.IDMP` checks its keywords only once given one."""
    t = np.linspace(0.0, 1.0, 3)
    return idmp.DMP(n_kernels=1).fit(t, t[:, None])


def _idmp(**keywords: Any) -> idmp.IDMP:
    return idmp.IDMP(_fitted_dmp(), **keywords)


#: Joints of the simulated arm (``pipeline/sim/phantom.urdf``): q_d has 3, z = (q_d, q_d') 6.
N_JOINTS = 3


def _field_path(value: Any) -> bool:
    try:
        parse_field(str(value))
    except ValueError:
        return False
    return True


#: A dotted message field with optional ``[i]`` indices (:func:`pipeline.logs.shapes.parse_field`).
FIELD_PATH = Rule(
    "a field path such as 'data', 'buttons[0]' or 'state.pose'", _field_path, bad="buttons[first]"
)
#: A non-empty name of a source (a log's stem).
CASE_NAME = Rule("a case name", lambda v: isinstance(v, str) and v != "", bad="")


@dataclass
class TopicsConfig:
    """ROS 2 topic names in the MCAP logs (:class:`pipeline.logs.haptic_log.Topics`); null means the
    log has no such topic."""

    pose: str = default(Topics, "pose")
    button: str | None = default(Topics, "button")
    wrench: str | None = default(Topics, "wrench")
    joints: str | None = default(Topics, "joints")


@dataclass
class DataConfig:
    """Which logs to read and how to cut them into demonstrations."""

    # Globs (relative to the directory the user runs from); a single string is accepted too.
    files: Any = field(default_factory=lambda: ["data/lasa/*.mcap"])
    topics: TopicsConfig = field(default_factory=TopicsConfig)
    # Field of the button message that is true while the user records ("data" for std_msgs/Bool,
    # "grey_button" for omni_msgs/OmniButtonEvent; the key of the sample's "buttons" in JSON logs).
    # An element of an array field is written with its index: "buttons[0]".
    button_field: str = ranged("data", FIELD_PATH)
    # Sample times: the messages' header stamps (the device's clock) or the recorder's log time.  The
    # demonstrations are always cut on log time, the one clock every topic shares.
    stamp: StampSource = ranged(StampSource.header, one_of(StampSource))
    # A dotted path to a Pose, Point, Vector3 or Transform inside the pose topic's message
    # (e.g. "state.pose" of a combined state message); null: found from the message type.
    pose_field: str | None = ranged(None, optional(FIELD_PATH))
    # Metres per unit of the pose topic's positions: 0.001 for a driver publishing millimetres (WPI's
    # geomagic_control pose, omni_msgs/OmniState).
    position_scale: float = ranged(1.0, positive("m per unit"))
    # The stylus frame (child_frame_id) when the pose topic is tf2_msgs/msg/TFMessage.
    frame: str | None = None
    # A device model (pipeline.robots.haptic_devices) whose forward kinematics give the pose from the joints
    # topic, for drivers that publish no pose; null: the pose topic is read.
    kinematics: str | None = ranged(None, optional(one_of(sorted(DEVICES))))
    # Directories or .msg files with the definitions of message types a bag does not carry.
    msg_paths: list[str] = ranged(
        [],
        each(Rule("an existing directory or .msg file", lambda v: Path(str(v)).exists(), bad="no/such/msg")),
    )
    on_truncated: OnTruncated = ranged(OnTruncated.salvage, one_of(OnTruncated))
    # Segments shorter than this are dropped as accidental clicks.
    min_samples: int = ranged(20, integer(1))
    # Which sources (file stems, e.g. "Angle", "A", "blocks_1") to keep; null keeps every file matched.
    cases: list[str] | None = ranged(None, optional(each(CASE_NAME, distinct=True)))
    # Which demonstrations (segment indices) of each source to keep; null keeps all.
    demos: list[int] | None = ranged(None, optional(each(integer(0), distinct=True)))


# The align stage's schema is the preprocessing parameters themselves: one definition, no copy.
AlignConfig = AlignParams


@dataclass
class DMPConfig:
    """Hyper-parameters of the DMP (1)-(5) and of DMP+ (:class:`idmp.DMP`, :class:`idmp.DMPPlus`)."""

    # auto: the fewest kernels within dmp.auto_tol (idmp.sizing.fewest_kernels); K, D auto: gains_for the
    # kernel count (int | float: a command line's K=5000 is an int).
    n_kernels: int | str = sized(idmp.DMP, "n_kernels", bad=0)
    # n_kernels=auto: the fewest kernels whose DMP is within this RMS deviation of the demonstration (m).
    auto_tol: float = ranged(3.5e-4, positive("m"))
    K: int | float | str = sized(idmp.DMP, "K", bad=0.0)
    D: int | float | str = sized(idmp.DMP, "D", bad=0.0)
    o: float = checked(idmp.DMP, "o", bad=0.0)
    placement: idmp.Placement = checked(idmp.DMP, "placement", bad="grid", convert=idmp.Placement)
    overlap: float = checked(idmp.DMP, "overlap", bad=1.0)
    scaling: idmp.Scaling = checked(idmp.DMP, "scaling", bad="log", convert=idmp.Scaling)
    # The library takes int(seed); numpy.random.default_rng refuses a negative one.
    seed: int = default(idmp.DMP, "seed", rule=integer(0))
    truncation: float = checked(idmp.DMPPlus, "truncation", bad=0.0)


@dataclass
class IDMPConfig:
    """Growth of the incremental DMP, Algorithm 1 (:class:`idmp.IDMP`)."""

    # auto: idmp.sizing.increments_for the base DMP's kernel count.
    max_increments: int | str = sized(idmp.IDMP, "max_increments", bad=-1, check=_idmp)
    # Stop once the criterion's error < tol (metres for rms and max; null grows to max_increments).
    tol: float | None = default(idmp.IDMP, "tol", rule=optional(library_rule(_idmp, "tol", bad=0.0)))
    # Algorithm 1's e = sum |x - x^N| (grows with the sample count), or the RMS or max deviation.
    criterion: idmp.StopCriterion = checked(
        idmp.IDMP, "criterion", bad="mean", convert=idmp.StopCriterion, check=_idmp
    )
    zeta: idmp.Zeta = checked(idmp.IDMP, "zeta", bad="tanh", convert=idmp.Zeta, check=_idmp)
    feature_scale: float = checked(idmp.IDMP, "feature_scale", bad=0.0, check=_idmp)
    # default_rng([seed, j]) refuses a negative seed.
    seed: int = default(idmp.IDMP, "seed", rule=integer(0))


class ReportKind(enum.StrEnum):
    """What ``report.md`` is about: the paper's claims checked (its experiments), or one's own skill --
    how well it reproduces the demonstrations, how it executed, and what to change (``experiment=own``
    and ``grow``)."""

    paper = "paper"
    skill = "skill"


@dataclass
class ExperimentConfig:
    """What the experiment is about; set by the presets in ``conf/experiment/``."""

    name: str = "quick"
    kind: Kind = ranged(Kind.self, one_of(Kind))
    report: ReportKind = ranged(ReportKind.paper, one_of(ReportKind))
    # Cases (source names) the base DMP is fitted on; empty for kind=self (every case is its own base).
    base: list[str] = field(default_factory=list)
    # Cases the IDMP is grown towards; empty for kind=self.
    targets: list[str] = field(default_factory=list)
    # Which demonstration of a case is the one fitted / grown towards.
    fit_demo: int = ranged(0, integer(0))
    # For the base DMP of styles/transfer: fit all demonstrations of the base case (4), not just one.
    fit_all_base_demos: bool = False
    # Experiment 1 compares within one run (so that one report holds the paper's Figure 3):
    # kernel counts -- every case is repeated per count, named "<case>.k<n>" (so no count twice); empty:
    # dmp.n_kernels alone;
    n_kernels: list[int] = ranged([], each(library_rule(idmp.DMP, "n_kernels", bad=0), distinct=True))
    # kernel placements -- "time" gives methods dmp/dmp_plus/idmp/dmp_equal_params, any other placement p
    # the same methods suffixed "_<p>" (dmp_random, ...); empty: dmp.placement alone;
    placements: list[idmp.Placement] = ranged(
        [], each(library_rule(idmp.DMP, "placement", bad="grid"), distinct=True)
    )
    # DMP+ solvers -- "local" (the DMP+ paper's per-kernel LWR) is method dmp_plus, "global" (one least
    # squares) dmp_plus_global.  The plan (align's tasks.json) carries all three to the later stages.
    dmp_plus_solvers: list[idmp.Solver] = ranged(
        [idmp.Solver.local], each(library_rule(idmp.DMPPlus, "solver", bad="lstsq"), distinct=True)
    )
    # kind=transfer: grow the targets in order, each skill continuing from the previous one's increments
    # (1 -> 2 -> 3 blocks, as the paper's Figure 8b), instead of each from the base DMP.
    chain: bool = False
    # Obstacle height (cubes) of each case's scene (experiment 3); a case not named has no obstacle.
    # At least one cube (pipeline.geometry.obstacle).
    blocks: dict[str, int] = ranged({}, values_of(integer(1)))


def _floats(v: Any) -> Any:
    return [float(x) for x in v] if isinstance(v, (list, tuple)) else float(v)


#: v0 or vinf alone: :class:`~idmp.control.Envelope` needs v0 >= vinf > 0, so each with the other equal to
#: it must be > 0 (v0 >= vinf itself is a relation, :data:`pipeline.config.validation.RELATIONS`).
_ENVELOPE_SCALE = library(lambda v: Envelope(v0=v, vinf=v), bad=0.0, expected="> 0 rad")


@dataclass
class EnvelopeConfig:
    """Performance envelope ``-k1 v(t) <= e <= k2 v(t)``, ``v = (v0 - vinf) exp(-kappa t) + vinf`` (rad);
    fields of :class:`idmp.control.Envelope`."""

    v0: float = default(Envelope, "v0", rule=_ENVELOPE_SCALE)
    vinf: float = default(Envelope, "vinf", rule=_ENVELOPE_SCALE)
    kappa: float = default(
        Envelope, "kappa", rule=library(lambda v: Envelope(kappa=v), bad=-1.0, expected=">= 0 1/s")
    )
    k1: float = checked(Envelope, "k1", bad=0.0, convert=_floats)
    k2: float = checked(Envelope, "k2", bad=0.0, convert=_floats)


@dataclass
class NNGainsConfig:
    """Gains of law (32) and update (44); fields of :class:`idmp.control.NNGains` (see its docstring)."""

    # The controller needs Lambda > kappa; alone, Lambda must pass that for kappa's least value, 0 (Lambda >
    # kappa itself is a relation, pipeline.config.validation.RELATIONS).
    Lambda: float = default(
        NNGains,
        "Lambda",
        _floats,
        rule=library(
            lambda v: AdaptiveNNController(Envelope(kappa=0.0), NNGains(Lambda=v)),
            bad=0.0,
            expected="> 0 1/s",
        ),
    )
    K_tau: float = default(NNGains, "K_tau", _floats, rule=at_least(0, "N m s/rad"))
    k_b: float = default(NNGains, "k_b", rule=at_least(0, "N m rad"))
    # F = k_b xi / (b (1 - xi^2)) is clipped at xi_max, below the pole at 1.
    xi_max: float = default(NNGains, "xi_max", rule=interval(0, 1, closed_low=False))
    gamma: float = default(NNGains, "gamma", rule=at_least(0))
    k_s: float = default(NNGains, "k_s", rule=at_least(0))
    robust_u: float = default(NNGains, "robust_u", _floats, rule=at_least(0, "N m"))
    # It divides: u tanh(u delta / varpi).
    robust_varpi: float = default(NNGains, "robust_varpi", rule=positive("N m rad/s"))
    # Gaussian widths per input of z = (q_d, q_d'): rad for q_d, rad/s for q_d'.
    # Each is checked by the library's network; there are two per joint of the simulated arm.
    widths: list[float] = default(
        NNGains,
        "widths",
        _floats,
        rule=each(library(lambda w: IncrementalRBF([w], 1), bad=0.0, expected="> 0"), length=2 * N_JOINTS),
    )
    add_radius: float = default(NNGains, "add_radius", rule=positive("widths"))
    normalise_gamma: bool = default(NNGains, "normalise_gamma")
    # Features are <= 1: a threshold of 1 would drop them all.
    s_min: float = default(NNGains, "s_min", rule=interval(0, 1, closed_low=True))
    # Lattice points per input of the fixed-centre baseline adaptive_nn.
    n_lattice: int = default(AdaptiveNNController, "n_lattice", rule=integer(1))


@dataclass
class PDGainsConfig:
    """PD with nominal gravity feed-forward: N m/rad, N m s/rad (:class:`idmp.control.PDController`)."""

    kp: float = default(PDController, "kp", _floats, rule=at_least(0, "N m/rad"))
    kd: float = default(PDController, "kd", _floats, rule=at_least(0, "N m s/rad"))
    gravity_compensation: bool = default(PDController, "gravity_compensation")


@dataclass
class ComputedTorqueGainsConfig:
    """Computed torque on the nominal model: omega_n^2 (1/s^2), 2 zeta omega_n (1/s)."""

    kp: float = default(ComputedTorqueController, "kp", _floats, rule=at_least(0, "1/s^2"))
    kd: float = default(ComputedTorqueController, "kd", _floats, rule=at_least(0, "1/s"))


@dataclass
class ControllerConfig:
    """Which controllers execute the planned skills, and every gain (31)-(50).

    ``methods``: any of ``pd``, ``computed_torque``, ``adaptive_nn`` (fixed lattice, fresh per
    trajectory), ``incremental_nn`` (the network learned on one trajectory is carried into the next)
    and ``incremental_nn_scratch`` (the same controller started from an empty network every time: the
    comparison that shows what reuse buys).
    """

    methods: list[Controller] = ranged(list(Controller), each(one_of(Controller), distinct=True))
    # null: the fixed envelope below (the paper's).  A distance (m): the envelope and the barrier gain
    # fitted to each plan (idmp.control.fit_envelope) so that inside the envelope the pen is within
    # that distance of the plan; v0/vinf, kappa and k_b below are then the fit's ratio, decay and floor.
    pen_bound: float | None = ranged(None, optional(positive("m")))
    envelope: EnvelopeConfig = field(default_factory=EnvelopeConfig)
    nn: NNGainsConfig = field(default_factory=NNGainsConfig)
    pd: PDGainsConfig = field(default_factory=PDGainsConfig)
    computed_torque: ComputedTorqueGainsConfig = field(default_factory=ComputedTorqueGainsConfig)


class Goals(enum.StrEnum):
    """Where each skill is executed to: its demonstration's goal, or each of experiment 3's nine targets."""

    demo = "demo"
    obstacle_targets = "obstacle_targets"


@dataclass
class PlacementConfig:
    """Task -> world similarity transform (:class:`pipeline.sim.Placement`): metres, radians."""

    translation: list[float] = default(Placement, "translation", list, rule=each(finite("m"), length=3))
    yaw: float = default(Placement, "yaw", rule=finite("rad"))
    scale: float = default(Placement, "scale", rule=positive())


@dataclass
class ContactConfig:
    """Compliant contact of the pen with the plane and the controller's force estimate
    (:class:`pipeline.sim.WritingPlane`)."""

    stiffness: float = default(WritingPlane, "stiffness", rule=positive("N/m"))
    damping: float = default(WritingPlane, "damping", rule=at_least(0, "N s/m"))
    friction: float = default(WritingPlane, "friction", rule=at_least(0))
    # F^_e = (1 + force_error) F_e: the force sensor reads low by the default's fraction; F^_e >= 0.
    force_error: float = default(WritingPlane, "force_error", rule=at_least(-1))
    # null: the scene's own default (pressed into the plane when writing, 0 for the obstacle task).
    press_depth: float | None = ranged(None, optional(at_least(0, "m")))
    contact_tol: float = default(WritingPlane, "contact_tol", rule=at_least(0, "m"))
    contact_band: float = default(WritingPlane, "contact_band", rule=at_least(0, "m"))
    # 0: pressed or not, a step in the command; > 0: the press faded in over this height above the plane.
    press_ramp: float = default(WritingPlane, "press_ramp", rule=at_least(0, "m"))


@dataclass
class SimConfig:
    """The pybullet execution of the planned skills (stage ``simulate``)."""

    enabled: bool = True
    scene: SceneKind = ranged(SceneKind.plane, one_of(SceneKind))
    goals: Goals = ranged(Goals.demo, one_of(Goals))
    # Also execute the base DMP (experiment 3: the 1-block skill) before the grown skills.
    include_base: bool = False
    # Cases to execute (null: every task of the experiment); e.g. [Angle].
    cases: list[str] | None = None
    dt: float = default(execute, "dt", rule=positive("s"))
    # Relative error of the nominal model's masses/inertias/COMs, and the seed of its signs.
    # The nominal model's factors 1 +- model_error must stay > 0.
    model_error: float = default(execute, "model_error", rule=interval(0, 1, closed_low=True))
    model_seed: int = default(execute, "model_seed", rule=integer(0))
    # Initial joint error q(0) = q_d(0) - q0_offset (rad).
    q0_offset: list[float] = ranged([0.0] * N_JOINTS, each(finite("rad"), length=N_JOINTS))
    tau_max: float = default(execute, "tau_max", rule=positive("N m"))
    # The share of tau_max a plan's nominal torque may take (pipeline/sim/time_scaling.py); the rest is
    # the controller's, for the model's error (sim.model_error) and the feedback.  A plan above it is
    # refused before simulation, or with time_scaling executed as many times slower as it needs.
    torque_budget: float = ranged(0.8, interval(0, 1, closed_low=False, closed_high=True))
    time_scaling: bool = False
    max_error: float = default(execute, "max_error", rule=positive("rad"))
    stop_on_violation: bool = default(execute, "stop_on_violation")
    check_every: int = default(execute, "check_every", rule=integer(1))
    solver_iterations: int = default(execute, "solver_iterations", rule=integer(1))
    placement: PlacementConfig = field(default_factory=PlacementConfig)
    anchor: Anchor = ranged(Anchor.origin, one_of(Anchor))
    contact: ContactConfig = field(default_factory=ContactConfig)
    # Rate at which the runs are logged to the recording (Hz; 50 keeps accuracy's 310 runs at ~15 MB of
    # the file, each sample of a series costing ~40 bytes); the artifacts keep every step.
    record_hz: float = ranged(50.0, positive("Hz"))
    # Window of the learning-transient metric first_second_rmse_m (s).
    first_window: float = default(run_metrics, "window", rule=positive("s"))


@dataclass
class SkillsConfig:
    """The skill store (:mod:`pipeline.skills.store`) and the stored skill a run grows.

    ``name`` and ``version`` are not for the command line: the app fills them from ``skill``
    (``NAME`` or ``NAME@vK``), resolving the latest version, so that a stage's key names the
    immutable version it read."""

    store: str = "skills"
    # Adding a style to a stored multi-style skill: its name (null: the case's, the log's stem).
    style: str | None = None
    name: str | None = None
    version: int | None = None


@dataclass
class Config:
    """The whole run.  ``stage`` is a plain field (a config group of that name would clash)."""

    # A stage name, a list of them, or "all" for the whole sequence.
    stage: Any = "all"
    # Parent of all run directories; the run directory itself is <run_root>/<exp.name>/<variant>.
    run_root: str = "runs"
    # Explicit run directory (DVC uses a fixed one); null derives it from the config.
    run_dir: str | None = None
    # A composed params.yaml (written by DVC) that replaces this config's method sections.
    params_file: str | None = None
    # Look for up-to-date artifacts of earlier stages in sibling run dirs when the run dir has none.
    adopt: bool = True
    # Write recording.rrd after each invocation.
    record: bool = True
    # Show tqdm progress bars.
    progress: bool = True
    # BLAS/OpenMP threads per run.  The matrices here are small (T x n), so extra BLAS threads mostly
    # spin; one thread per process is as fast and leaves the cores to the variants of a sweep.
    # null keeps the libraries' default.
    threads: int | None = 1
    # Worker processes a stage runs its independent cases in (simulate, grow_idmp, score); null: every
    # core, but one inside a sweep whose launcher runs variants in parallel.  Results do not depend on it.
    jobs: int | None = None
    # A stored skill to grow (NAME: its latest version; NAME@vK: that one), saved as the next version
    # once the run is scored; a name not in the store is created from the logs (v1: the DMP).
    skill: str | None = None
    skills: SkillsConfig = field(default_factory=SkillsConfig)
    exp: ExperimentConfig = field(default_factory=ExperimentConfig)
    data: DataConfig = field(default_factory=DataConfig)
    align: AlignConfig = field(default_factory=AlignConfig)
    dmp: DMPConfig = field(default_factory=DMPConfig)
    idmp: IDMPConfig = field(default_factory=IDMPConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    sim: SimConfig = field(default_factory=SimConfig)


#: Sections of the config that describe the method (everything a result depends on).
METHOD_SECTIONS = ("exp", "data", "align", "dmp", "idmp", "controller", "sim")


def register() -> None:
    """Store the schema nodes and the resolvers ``conf/config.yaml`` uses; idempotent, so both the app
    and the Hydra plugin may call it."""
    ConfigStore.instance().store(name="pipeline_schema", node=Config)
    register_resolvers()


register()


def dump_params(path: str, overrides: list[str] | None = None) -> None:
    """Write the composed default configuration to ``path``, as DVC's Hydra integration does
    (``dvc exp run`` rewrites it; ``dvc repro`` reads it as it is)."""
    from pathlib import Path

    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    conf = Path(__file__).resolve().parents[2] / "conf"
    with initialize_config_dir(str(conf), version_base=None):
        cfg = compose("config", overrides=overrides or [])
    OmegaConf.resolve(cfg)
    Path(path).write_text(OmegaConf.to_yaml(cfg), encoding="utf-8")
