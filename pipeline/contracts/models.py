"""Artifacts of ``fit_dmp`` and ``grow_idmp``: the model files, and which case's model each one holds.

``fit_dmp`` writes ``models/<base>[.<placement>].dmp.npz`` (the base DMPs that ``grow_idmp`` grows),
``grow_idmp`` writes ``skills/<case>[.<placement>].idmp.npz`` (a multi-style skill: one file,
``<base>.styles.idmp.npz``, for all its styles).  ``models.json`` in each stage directory is the
:class:`ModelIndex`: case -> placement -> file.  Every file is read back by :func:`idmp.load` as the
kind that was saved.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import idmp
from pipeline.runtime import artifacts

INDEX = "models.json"
BASE_MODELS = "models"
SKILLS = "skills"
#: ``fit_dmp`` of a run growing a stored skill: the controller network stored with it (the weights the
#: run's incremental controller starts from), as :meth:`idmp.control.IncrementalRBF.state` gave them.
STORED_NETWORK = "stored_network.npz"


@dataclass(kw_only=True)
class ModelIndex:
    """Which file (relative to the stage directory) holds the model of a case and placement.

    ``first`` names the placement a case's model is taken from when none is asked for.
    """

    files: dict[str, dict[str, str]] = field(default_factory=dict)
    first: dict[str, str] = field(default_factory=dict)

    def add(self, case: str, placement: str, file: str) -> None:
        self.files.setdefault(case, {})[placement] = file
        self.first.setdefault(case, placement)

    def file(self, case: str, placement: str | None = None) -> str:
        return self.files[case][self.first[case] if placement is None else placement]

    def __contains__(self, case: str) -> bool:
        return case in self.files


def base_model_file(base_name: str, placement: str, first: bool) -> str:
    """``models/<base>.dmp.npz``; other placements than the first get ``.<placement>``."""
    return f"{BASE_MODELS}/{base_name}{'' if first else '.' + placement}.dmp.npz"


def skill_file(case: str, placement: str, first: bool) -> str:
    return f"{SKILLS}/{case}{'' if first else '.' + placement}.idmp.npz"


def styles_file(base_name: str) -> str:
    return f"{SKILLS}/{base_name}.styles.idmp.npz"


def save_index(out: Path, index: ModelIndex) -> Path:
    return artifacts.save_json(out / INDEX, index)


def load_index(stage_dir: Path) -> ModelIndex:
    raw: dict[str, Any] = artifacts.load_json(stage_dir / INDEX)
    return ModelIndex(files=raw["files"], first=raw["first"])


def load_model(stage_dir: Path, case: str, placement: str | None = None) -> Any:
    """The model of a case (a DMP from ``fit_dmp``, an IDMP from ``grow_idmp``)."""
    return idmp.load(stage_dir / load_index(stage_dir).file(case, placement))


def load_stored_network(stage_dir: Path) -> dict[str, Any] | None:
    """The stored skill's network that ``fit_dmp`` took from the store, or None (none stored)."""
    path = stage_dir / STORED_NETWORK
    if not path.exists():
        return None
    with np.load(path, allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}
