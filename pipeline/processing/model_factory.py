"""Library models built from the ``dmp`` config section, and their rollouts towards a target."""

from __future__ import annotations

import dataclasses
import inspect
from typing import Any

import numpy as np


def make(cls: type, section: Any, **override: Any) -> Any:
    """``cls(**section, **override)``, passing only the keys ``cls`` accepts (DMP+ alone takes
    ``truncation``).

    ``section`` is a config section as its schema dataclass (the ``dmp`` section's
    :class:`pipeline.config.DMPConfig`; typed ``Any`` here, as this layer is below the schema's).
    """
    kwargs = {**dataclasses.asdict(section), **override}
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
