"""Artifacts of ``fit_dmp`` and ``grow_idmp``: every method's rollout against its target.

``rollouts.npz`` in each of the two stage directories holds :class:`Rollout` records (``grow_idmp``'s
IDMP rollouts carry the growth fields too).  A record names its method by explicit fields
(``method``, ``placement``, ``solver``); :attr:`Rollout.label` is the name ``scores.csv`` shows,
composed once by :func:`method_label` and never parsed back.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from idmp import Placement, Solver
from pipeline.runtime import artifacts

ROLLOUTS = "rollouts.npz"


class Method(enum.StrEnum):
    """The trajectory methods, in the order the score table lists them."""

    dmp = "dmp"  # DMP (1)-(5) fitted to the target (experiment 1: the base DMP itself)
    dmp_plus = "dmp_plus"  # DMP+ fitted to the target
    dmp_base = "dmp_base"  # the base DMP generalised to the target's start, goal and duration
    dmp_equal_params = "dmp_equal_params"  # a DMP with as many weights as the grown IDMP
    idmp = "idmp"  # the base DMP grown towards the target, Algorithm 1


def method_label(
    method: Method | str,
    placement: Placement | str = Placement.time,
    solver: Solver | str = Solver.local,
    *,
    show_placement: bool = False,
) -> str:
    """The method's name in ``scores.csv``: ``dmp``, ``dmp_plus_global``, ``idmp_random``, ...

    The DMP+ solver is named unless it is the DMP+ paper's ``local`` one; the placement only when
    the plan compares placements (``show_placement``) and it is not the default ``time``.
    """
    name = Method(method).value
    if (solver := Solver(solver)) is not Solver.local:
        name += f"_{solver.value}"
    return name + (placement_suffix(placement) if show_placement else "")


def placement_suffix(placement: Placement | str) -> str:
    """``""`` for kernels evenly spaced in time (the default), else ``_<placement>``."""
    placement = Placement(placement)
    return "" if placement is Placement.time else f"_{placement.value}"


@dataclass(kw_only=True)
class Rollout:
    """One method's rollout of one case, on the target's time grid.

    Attributes
    ----------
    case, method, placement, solver : str
        What was rolled out (``solver`` is DMP+'s; ``local`` for the others).
    label : str
        The method's name in ``scores.csv`` (:func:`method_label`).
    t : ndarray, shape (T,)
    y : ndarray, shape (T, d)
        The rollout, generalised to the target's start, goal and duration.
    target : ndarray, shape (T, d)
    fit_s : float
        Wall time of the fit or the growth (not a score: it goes to ``timings.json``).
    n_params : int
        Learnt weights per dimension.
    style : str or None
        The style of a multi-style skill.
    increments : int or None
        IDMP only: the nodes added, M.
    errors : ndarray, shape (M + 1,), or None
        IDMP only: Algorithm 1's e of every transition state.
    history : ndarray, shape (M + 1, T, d), or None
        IDMP only: the rollout of every transition state m = 0..M (m = 0: the base DMP).
    """

    case: str
    method: Method
    label: str
    t: np.ndarray
    y: np.ndarray
    target: np.ndarray
    fit_s: float
    n_params: int
    placement: str = "time"
    solver: str = "local"
    style: str | None = None
    increments: int | None = None
    errors: np.ndarray | None = field(default=None, repr=False)
    history: np.ndarray | None = field(default=None, repr=False)

    @property
    def grown(self) -> bool:
        return self.errors is not None


def save(out: Path, rollouts: Sequence[Rollout]) -> Path:
    records = [{k: v for k, v in artifacts.record_of(r).items() if v is not None} for r in rollouts]
    return artifacts.save_records(out / ROLLOUTS, records)


def load(stage_dir: Path, with_history: bool = True) -> list[Rollout]:
    """The stage's rollouts; without ``with_history`` the grown ones' ``history`` (a rollout per
    increment: most of the file) is left unread (None)."""
    out = []
    for r in artifacts.load_records(stage_dir / ROLLOUTS, skip=() if with_history else ("history",)):
        rollout = artifacts.from_record(Rollout, r)
        rollout.method = Method(rollout.method)
        out.append(rollout)
    return out


def targets_by_case(rollouts: Sequence[Rollout]) -> dict[str, list[np.ndarray]]:
    """Each case's targets, the cases in the order they first appear (what its 3-D view frames)."""
    out: dict[str, list[np.ndarray]] = {}
    for r in rollouts:
        out.setdefault(r.case, []).append(r.target)
    return out
