"""What a stage may touch: the typed config sections it declares, the directories of the stages it
needs, its own output; and the interface every stage module provides (:class:`StageModule`)."""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    import rerun as rr
    import rerun.blueprint as rrb


class UndeclaredSectionError(LookupError):
    """A stage read a config section it does not declare: its cache key would not cover what it read.

    Not an :class:`AttributeError`, so that no ``getattr(cfg, name, default)`` or ``hasattr`` hides it.
    """


class StageConfig:
    """The typed configuration of one stage: exactly the sections it declares, by attribute.

    ``cfg.sim`` is the :class:`pipeline.config.SimConfig` of a stage that declares ``sim``; any other
    section of the configuration raises :class:`UndeclaredSectionError`.  The sections read so far are
    kept (:attr:`read`), so that a test can hold the declarations to what the stage reads.

    Parameters
    ----------
    stage : str
        The stage's name in the registry (named by the error).
    sections : mapping of str to object
        The declared sections, each as its schema dataclass (``OmegaConf.to_object`` of the node).
    known : collection of str
        Every section name of the configuration: reading one of them undeclared is the stage's error;
        any other name is a plain :class:`AttributeError`.
    """

    __slots__ = ("_known", "_read", "_sections", "_stage")

    def __init__(self, stage: str, sections: Mapping[str, Any], known: Collection[str]) -> None:
        self._stage = stage
        self._sections = dict(sections)
        self._known = frozenset(known) | frozenset(sections)
        self._read: set[str] = set()

    @property
    def stage(self) -> str:
        """The stage these sections are of."""
        return self._stage

    @property
    def declared(self) -> tuple[str, ...]:
        """The sections the stage declares, in declaration order."""
        return tuple(self._sections)

    @property
    def read(self) -> frozenset[str]:
        """The declared sections read so far (in this process)."""
        return frozenset(self._read)

    def __getattr__(self, name: str) -> Any:
        # Private and special names are looked up by copy and pickle (a worker receives the context).
        if name.startswith("_"):
            raise AttributeError(name)
        if name in self._sections:
            self._read.add(name)
            return self._sections[name]
        if name in self._known:
            raise UndeclaredSectionError(
                f"stage {self._stage!r} read config section {name!r}, which it does not declare "
                f"(it declares {list(self._sections)}): add it to the stage's sections in "
                "pipeline.registry.STAGES, so that its cache key covers it"
            )
        raise AttributeError(f"the configuration has no section {name!r} (stage {self._stage!r})")

    def __repr__(self) -> str:
        return f"StageConfig({self._stage!r}, sections={list(self._sections)})"


@dataclass(frozen=True)
class StageContext:
    """The arguments of a stage's ``run``.

    Attributes
    ----------
    name : str
        The stage's name in the registry.
    cfg : StageConfig
        The typed sections the stage declares (``ctx.cfg.sim.dt``); reading another one raises
        :class:`UndeclaredSectionError`.
    out : Path
        The stage's own output directory, empty when ``run`` starts.
    inputs : dict of str to Path
        Output directory of every stage this one needs, by stage name.
    progress : bool
        Whether to show progress bars.
    jobs : int
        Worker processes the stage may run its independent cases in (:mod:`pipeline.runtime.parallel`).
    """

    name: str
    cfg: StageConfig
    out: Path
    inputs: dict[str, Path]
    progress: bool = True
    jobs: int = 1

    def input(self, stage: str) -> Path:
        """The output directory of a stage this one needs (a KeyError names an undeclared need)."""
        return self.inputs[stage]


@runtime_checkable
class StageModule(Protocol):
    """What every stage module (``pipeline/stages/<name>``) provides; the registry checks it when it is
    built (:func:`pipeline.registry.declare`)."""

    #: The stage's entity root in the recording (``/sim``).
    ROOT: str

    def run(self, ctx: StageContext) -> list[Path]:
        """Read the needs' artifacts, compute, write the stage's own into ``ctx.out``; their paths."""
        ...

    def record(self, rec: rr.RecordingStream, stage_dir: Path, cfg: StageConfig) -> None:
        """Log the stage's artifacts in ``stage_dir`` to the recording."""
        ...

    def views(self, stage_dir: Path, cfg: StageConfig) -> rrb.Container | rrb.View:
        """The blueprint tab that shows what :meth:`record` logs."""
        ...


#: The functions of :class:`StageModule`, and all its members (its attributes first), as declared there.
STAGE_FUNCTIONS: tuple[str, ...] = tuple(
    n for n, v in vars(StageModule).items() if callable(v) and not n.startswith("_")
)
STAGE_MEMBERS: tuple[str, ...] = (*StageModule.__annotations__, *STAGE_FUNCTIONS)


def missing_members(module: object) -> list[str]:
    """The members of :class:`StageModule` that ``module`` lacks, or has but cannot call."""
    return [
        m
        for m in STAGE_MEMBERS
        if not hasattr(module, m) or (m in STAGE_FUNCTIONS and not callable(getattr(module, m)))
    ]
