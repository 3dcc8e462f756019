"""idmp: Dynamical Movement Primitives, DMP+ and incremental DMPs (IDMP).

Pure numpy/scipy mathematics; no files beyond a model's own ``save`` and :func:`load`, no
configuration framework, no visualisation. Equation numbers refer to the paper this package
implements, "A Trajectory and Force Dual-incremental Robot Skill Learning and Generalization
Framework using Improved Dynamical Movement Primitives and Adaptive Neural Network Control".
"""

from . import sizing
from .basis import Placement
from .dmp import DMP
from .dmp_plus import DMPPlus, Solver
from .errors import ParameterError
from .incremental import IDMP, StopCriterion, stop_error
from .persistence import load
from .primitive import Primitive
from .scaling import DegenerateGoalWarning, Scaling
from .transition import TransitionState, Zeta

__all__ = [
    "DMP",
    "DMPPlus",
    "IDMP",
    "Primitive",
    "TransitionState",
    "load",
    "sizing",
    "stop_error",
    "Placement",
    "Scaling",
    "Solver",
    "StopCriterion",
    "Zeta",
    "DegenerateGoalWarning",
    "ParameterError",
]
__version__ = "0.1.0"
