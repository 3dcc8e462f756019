"""Tracking controllers with a performance envelope (Section 4 of the paper).

The envelope, the barrier Lyapunov terms, the incremental RBF network and the controllers.  Pure
numpy/scipy (numba optional); no simulator here.
"""

from idmp.control.controllers import (
    CONTROLLERS,
    AdaptiveNNController,
    ComputedTorqueController,
    Controller,
    ControllerKind,
    DynamicsModel,
    IncrementalNNController,
    NNGains,
    PDController,
    Plan,
    computed_torque,
    make_controller,
    nn_step,
    pd_torque,
    weight_rate,
)
from idmp.control.envelope import Envelope, active_bound, barrier_feedback, blf_value
from idmp.control.fitting import fit_envelope, joint_shares, width_rate
from idmp.control.rbf import IncrementalRBF
from idmp.control.tracking_metrics import (
    cartesian_rmse,
    envelope_violations,
    first_window_error,
    joint_max,
    joint_rms,
    outside_envelope,
    tracking_summary,
)

__all__ = [
    "CONTROLLERS",
    "ControllerKind",
    "make_controller",
    "AdaptiveNNController",
    "ComputedTorqueController",
    "Controller",
    "DynamicsModel",
    "IncrementalNNController",
    "NNGains",
    "PDController",
    "Plan",
    "computed_torque",
    "nn_step",
    "pd_torque",
    "weight_rate",
    "Envelope",
    "active_bound",
    "barrier_feedback",
    "blf_value",
    "fit_envelope",
    "joint_shares",
    "width_rate",
    "IncrementalRBF",
    "cartesian_rmse",
    "envelope_violations",
    "first_window_error",
    "joint_max",
    "joint_rms",
    "outside_envelope",
    "tracking_summary",
]
