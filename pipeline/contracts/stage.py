"""What a stage may touch: its configuration, the directories of the stages it needs, its own output."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig


@dataclass(frozen=True)
class StageContext:
    """The arguments of a stage's ``run``.

    Attributes
    ----------
    name : str
        The stage's name in the registry.
    cfg : DictConfig
        The composed configuration (a stage reads only its own sections).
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
    cfg: DictConfig
    out: Path
    inputs: dict[str, Path]
    progress: bool = True
    jobs: int = 1

    def input(self, stage: str) -> Path:
        """The output directory of a stage this one needs (a KeyError names an undeclared need)."""
        return self.inputs[stage]
