"""pybullet world: the PHANToM-like arm (Premium 1.5 parameters), its scenes, and torque-controlled
execution."""

from pipeline.sim.arm import Arm, RigidBodyModel, nominal_model, perturbed_urdf
from pipeline.sim.execute import SimResult, execute
from pipeline.sim.phantom_kinematics import ArmGeometry, forward, inverse, jacobian, joint_plan
from pipeline.sim.placement import Placement
from pipeline.sim.scenes import ObstacleScene, WritingPlane

__all__ = [
    "Arm",
    "RigidBodyModel",
    "nominal_model",
    "perturbed_urdf",
    "SimResult",
    "execute",
    "ArmGeometry",
    "forward",
    "inverse",
    "jacobian",
    "joint_plan",
    "Placement",
    "ObstacleScene",
    "WritingPlane",
]
