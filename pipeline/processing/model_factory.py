"""Library models built from the ``dmp`` config section, and their rollouts towards a target."""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

import idmp
from idmp import sizing


def make(cls: type, section: Any, **override: Any) -> Any:
    """``cls(**section, **override)``, passing only the keys ``cls`` accepts (DMP+ alone takes
    ``truncation``).

    ``section`` is a config section as its schema dataclass (the ``dmp`` section's
    :class:`pipeline.config.DMPConfig`; typed ``Any`` here, as this layer is below the schema's).
    """
    kwargs = {**dataclasses.asdict(section), **override}
    unresolved = [k for k in ("n_kernels", "K", "D") if kwargs.get(k) == sizing.AUTO]
    if unresolved:
        raise ValueError(f"make: {', '.join(unresolved)} = auto must be resolved first (sized_dmp)")
    # Keyword arguments a subclass forwards (**kwargs) are those of its bases' constructors.
    accepted = {
        name
        for klass in cls.__mro__
        if "__init__" in vars(klass)
        for name in inspect.signature(klass.__init__).parameters
    }
    return cls(**{k: v for k, v in kwargs.items() if k in accepted})


def rollout_to(model: Any, t: np.ndarray, target: np.ndarray) -> np.ndarray:
    """A rollout generalised to the target's start, goal and duration, on the target's times."""
    return np.asarray(model.rollout(t, x0=target[0], g=target[-1], tau=float(t[-1] - t[0])))


def generalise(model: Any, t: np.ndarray, start: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Rollouts of a skill from ``start`` to each target, by changing g: (K, T, d)."""
    tau = float(t[-1] - t[0])
    return np.stack([np.asarray(model.rollout(t, x0=start, g=g, tau=tau)) for g in targets])


def sized_dmp(section: Any, demos: Sequence[Any], n_kernels: int | None = None) -> dict[str, Any]:
    """``n_kernels``, ``K`` and ``D`` of the ``dmp`` section for the demonstrations ``demos`` (records
    with ``t, x, xd, xdd``), each ``auto`` resolved by :mod:`idmp.sizing` (``n_kernels`` given: that
    count instead of the section's, a task's or an equal-parameter DMP's).

    ``n_kernels = auto``: :func:`auto_kernels`; ``K = auto``: :func:`idmp.sizing.gains_for` the kernel
    count; ``D = auto``: critically damped, :math:`2\\sqrt{K}`, whatever ``K`` is.
    """
    n = section.n_kernels if n_kernels is None else n_kernels
    n = auto_kernels(section, demos) if n == sizing.AUTO else int(n)
    return {"n_kernels": n, **_gains(section, n)}


def _gains(section: Any, n: int) -> dict[str, float]:
    K = sizing.gains_for(n)[0] if section.K == sizing.AUTO else float(section.K)
    D = 2.0 * math.sqrt(K) if section.D == sizing.AUTO else float(section.D)
    return {"K": K, "D": D}


def auto_kernels(section: Any, demos: Sequence[Any]) -> int:
    """The kernel count of ``dmp.n_kernels = auto``: the fewest on :func:`idmp.sizing.kernel_ladder`
    whose DMP (with the section's gains, ``auto`` ones following the count) reproduces ``demos`` within
    ``dmp.auto_tol`` RMS, up to :func:`idmp.sizing.kernels_for` their mean duration."""
    duration = float(np.mean([d.t[-1] - d.t[0] for d in demos]))

    def build(n: int) -> idmp.DMP:
        return make(idmp.DMP, section, n_kernels=n, **_gains(section, n))

    fields = [[getattr(d, f) for d in demos] for f in ("t", "x", "xd", "xdd")]
    best = sizing.fewest_kernels(build, *fields, tol=section.auto_tol, maximum=sizing.kernels_for(duration))
    return int(best.n_kernels)


def increments_cap(max_increments: int | str, n_kernels: int) -> int:
    """``idmp.max_increments``, ``auto`` resolved by :func:`idmp.sizing.increments_for` the base's
    kernel count."""
    return sizing.increments_for(n_kernels) if max_increments == sizing.AUTO else int(max_increments)
