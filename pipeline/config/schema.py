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
import inspect
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore

import idmp
from idmp.control import AdaptiveNNController, ComputedTorqueController, Envelope, NNGains, PDController
from pipeline.contracts.plan import Kind
from pipeline.contracts.runs import Controller
from pipeline.logs.haptic_log import Topics
from pipeline.processing.preprocess import AlignParams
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


def default(owner: Any, name: str, convert: Any = None) -> Any:
    """A schema field whose default is the library's (``convert`` turns an array default into a list)."""
    return field(default_factory=lambda: (convert or (lambda v: v))(library_default(owner, name)))


class StampSource(enum.StrEnum):
    """Where a sample's time comes from: its message's ``header.stamp`` or the recorder's log time."""

    header = "header"
    log = "log"


class OnTruncated(enum.StrEnum):
    """What ingest does with a truncated MCAP file (a device that lost power mid-recording)."""

    salvage = "salvage"
    refuse = "refuse"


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
    button_field: str = "data"
    # Sample times: the messages' header stamps (the device's clock) or the recorder's log time.  The
    # demonstrations are always cut on log time, the one clock every topic shares.
    stamp: StampSource = StampSource.header
    # A dotted path to a Pose, Point, Vector3 or Transform inside the pose topic's message
    # (e.g. "state.pose" of a combined state message); null: found from the message type.
    pose_field: str | None = None
    # Metres per unit of the pose topic's positions: 0.001 for a driver publishing millimetres (WPI's
    # geomagic_control pose, omni_msgs/OmniState).
    position_scale: float = 1.0
    # The stylus frame (child_frame_id) when the pose topic is tf2_msgs/msg/TFMessage.
    frame: str | None = None
    # A device model (pipeline.robots.haptic_devices) whose forward kinematics give the pose from the joints
    # topic, for drivers that publish no pose; null: the pose topic is read.
    kinematics: str | None = None
    # Directories or .msg files with the definitions of message types a bag does not carry.
    msg_paths: list[str] = field(default_factory=list)
    on_truncated: OnTruncated = OnTruncated.salvage
    # Segments shorter than this are dropped as accidental clicks.
    min_samples: int = 20
    # Which sources (file stems, e.g. "Angle", "A", "blocks_1") to keep; null keeps every file matched.
    cases: list[str] | None = None
    # Which demonstrations (segment indices) of each source to keep; null keeps all.
    demos: list[int] | None = None


# The align stage's schema is the preprocessing parameters themselves: one definition, no copy.
AlignConfig = AlignParams


@dataclass
class DMPConfig:
    """Hyper-parameters of the DMP (1)-(5) and of DMP+ (:class:`idmp.DMP`, :class:`idmp.DMPPlus`)."""

    n_kernels: int = default(idmp.DMP, "n_kernels")
    K: float = default(idmp.DMP, "K")
    D: float = default(idmp.DMP, "D")
    o: float = default(idmp.DMP, "o")
    placement: idmp.Placement = default(idmp.DMP, "placement", idmp.Placement)
    overlap: float = default(idmp.DMP, "overlap")
    scaling: idmp.Scaling = default(idmp.DMP, "scaling", idmp.Scaling)
    seed: int = default(idmp.DMP, "seed")
    truncation: float = default(idmp.DMPPlus, "truncation")


@dataclass
class IDMPConfig:
    """Growth of the incremental DMP, Algorithm 1 (:class:`idmp.IDMP`)."""

    max_increments: int = default(idmp.IDMP, "max_increments")
    # Stop when e = sum |x - x^N| < tol; null grows to max_increments.
    tol: float | None = default(idmp.IDMP, "tol")
    zeta: idmp.Zeta = default(idmp.IDMP, "zeta", idmp.Zeta)
    feature_scale: float = default(idmp.IDMP, "feature_scale")
    seed: int = default(idmp.IDMP, "seed")


@dataclass
class ExperimentConfig:
    """What the experiment is about; set by the presets in ``conf/experiment/``."""

    name: str = "quick"
    kind: Kind = Kind.self
    # Cases (source names) the base DMP is fitted on; empty for kind=self (every case is its own base).
    base: list[str] = field(default_factory=list)
    # Cases the IDMP is grown towards; empty for kind=self.
    targets: list[str] = field(default_factory=list)
    # Which demonstration of a case is the one fitted / grown towards.
    fit_demo: int = 0
    # For the base DMP of styles/transfer: fit all demonstrations of the base case (4), not just one.
    fit_all_base_demos: bool = False
    # Experiment 1 compares within one run (so that one report holds the paper's Figure 3):
    # kernel counts -- every case is repeated per count, named "<case>.k<n>"; empty: dmp.n_kernels alone;
    n_kernels: list[int] = field(default_factory=list)
    # kernel placements -- "time" gives methods dmp/dmp_plus/idmp/dmp_equal_params, any other placement p
    # the same methods suffixed "_<p>" (dmp_random, ...); empty: dmp.placement alone;
    placements: list[idmp.Placement] = field(default_factory=list)
    # DMP+ solvers -- "local" (the DMP+ paper's per-kernel LWR) is method dmp_plus, "global" (one least
    # squares) dmp_plus_global.  The plan (align's tasks.json) carries all three to the later stages.
    dmp_plus_solvers: list[idmp.Solver] = field(default_factory=lambda: [idmp.Solver.local])
    # kind=transfer: grow the targets in order, each skill continuing from the previous one's increments
    # (1 -> 2 -> 3 blocks, as the paper's Figure 8b), instead of each from the base DMP.
    chain: bool = False
    # Obstacle height (cubes) of each case's scene (experiment 3); a case not named has no obstacle.
    blocks: dict[str, int] = field(default_factory=dict)


def _floats(v: Any) -> Any:
    return [float(x) for x in v] if isinstance(v, (list, tuple)) else float(v)


@dataclass
class EnvelopeConfig:
    """Performance envelope ``-k1 v(t) <= e <= k2 v(t)``, ``v = (v0 - vinf) exp(-kappa t) + vinf`` (rad);
    fields of :class:`idmp.control.Envelope`."""

    v0: float = default(Envelope, "v0")
    vinf: float = default(Envelope, "vinf")
    kappa: float = default(Envelope, "kappa")
    k1: float = default(Envelope, "k1", _floats)
    k2: float = default(Envelope, "k2", _floats)


@dataclass
class NNGainsConfig:
    """Gains of law (32) and update (44); fields of :class:`idmp.control.NNGains` (see its docstring)."""

    Lambda: float = default(NNGains, "Lambda", _floats)
    K_tau: float = default(NNGains, "K_tau", _floats)
    k_b: float = default(NNGains, "k_b")
    xi_max: float = default(NNGains, "xi_max")
    gamma: float = default(NNGains, "gamma")
    k_s: float = default(NNGains, "k_s")
    robust_u: float = default(NNGains, "robust_u", _floats)
    robust_varpi: float = default(NNGains, "robust_varpi")
    # Gaussian widths per input of z = (q_d, q_d'): rad for q_d, rad/s for q_d'.
    widths: list[float] = default(NNGains, "widths", _floats)
    add_radius: float = default(NNGains, "add_radius")
    normalise_gamma: bool = default(NNGains, "normalise_gamma")
    s_min: float = default(NNGains, "s_min")
    # Lattice points per input of the fixed-centre baseline adaptive_nn.
    n_lattice: int = default(AdaptiveNNController, "n_lattice")


@dataclass
class PDGainsConfig:
    """PD with nominal gravity feed-forward: N m/rad, N m s/rad (:class:`idmp.control.PDController`)."""

    kp: float = default(PDController, "kp", _floats)
    kd: float = default(PDController, "kd", _floats)
    gravity_compensation: bool = default(PDController, "gravity_compensation")


@dataclass
class ComputedTorqueGainsConfig:
    """Computed torque on the nominal model: omega_n^2 (1/s^2), 2 zeta omega_n (1/s)."""

    kp: float = default(ComputedTorqueController, "kp", _floats)
    kd: float = default(ComputedTorqueController, "kd", _floats)


@dataclass
class ControllerConfig:
    """Which controllers execute the planned skills, and every gain (31)-(50).

    ``methods``: any of ``pd``, ``computed_torque``, ``adaptive_nn`` (fixed lattice, fresh per
    trajectory), ``incremental_nn`` (the network learned on one trajectory is carried into the next)
    and ``incremental_nn_scratch`` (the same controller started from an empty network every time: the
    comparison that shows what reuse buys).
    """

    methods: list[Controller] = field(default_factory=lambda: list(Controller))
    envelope: EnvelopeConfig = field(default_factory=EnvelopeConfig)
    nn: NNGainsConfig = field(default_factory=NNGainsConfig)
    pd: PDGainsConfig = field(default_factory=PDGainsConfig)
    computed_torque: ComputedTorqueGainsConfig = field(default_factory=ComputedTorqueGainsConfig)


class SceneKind(enum.StrEnum):
    """The world a skill is executed in: the writing plane, or the plane plus experiment 3's obstacle."""

    plane = "plane"
    obstacle = "obstacle"


class Goals(enum.StrEnum):
    """Where each skill is executed to: its demonstration's goal, or each of experiment 3's nine targets."""

    demo = "demo"
    obstacle_targets = "obstacle_targets"


@dataclass
class PlacementConfig:
    """Task -> world similarity transform (:class:`pipeline.sim.Placement`): metres, radians."""

    translation: list[float] = default(Placement, "translation", list)
    yaw: float = default(Placement, "yaw")
    scale: float = default(Placement, "scale")


@dataclass
class ContactConfig:
    """Compliant contact of the pen with the plane and the controller's force estimate
    (:class:`pipeline.sim.WritingPlane`)."""

    stiffness: float = default(WritingPlane, "stiffness")
    damping: float = default(WritingPlane, "damping")
    friction: float = default(WritingPlane, "friction")
    # F^_e = (1 + force_error) F_e: the force sensor reads low by the default's fraction.
    force_error: float = default(WritingPlane, "force_error")
    # null: the scene's own default (pressed into the plane when writing, 0 for the obstacle task).
    press_depth: float | None = None
    contact_tol: float = default(WritingPlane, "contact_tol")
    contact_band: float = default(WritingPlane, "contact_band")


@dataclass
class SimConfig:
    """The pybullet execution of the planned skills (stage ``simulate``)."""

    enabled: bool = True
    scene: SceneKind = SceneKind.plane
    goals: Goals = Goals.demo
    # Also execute the base DMP (experiment 3: the 1-block skill) before the grown skills.
    include_base: bool = False
    # Cases to execute (null: every task of the experiment); e.g. [Angle].
    cases: list[str] | None = None
    dt: float = default(execute, "dt")
    # Relative error of the nominal model's masses/inertias/COMs, and the seed of its signs.
    model_error: float = default(execute, "model_error")
    model_seed: int = default(execute, "model_seed")
    # Initial joint error q(0) = q_d(0) - q0_offset (rad).
    q0_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    tau_max: float = default(execute, "tau_max")
    max_error: float = default(execute, "max_error")
    stop_on_violation: bool = default(execute, "stop_on_violation")
    check_every: int = default(execute, "check_every")
    solver_iterations: int = default(execute, "solver_iterations")
    placement: PlacementConfig = field(default_factory=PlacementConfig)
    anchor: Anchor = Anchor.origin
    contact: ContactConfig = field(default_factory=ContactConfig)
    # Rate at which the runs are logged to the recording (Hz; 50 keeps accuracy's 310 runs at ~15 MB of
    # the file, each sample of a series costing ~40 bytes); the artifacts keep every step.
    record_hz: float = 50.0
    # Window of the learning-transient metric first_second_rmse_m (s).
    first_window: float = default(run_metrics, "window")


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
