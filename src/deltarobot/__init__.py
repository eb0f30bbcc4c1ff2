"""deltarobot: model, simulate and control 3-DOF Delta parallel robots.

The public API is what ``__all__`` lists; everything is in SI units and radians.
"""

from . import control, disturbances, metrics, presets, references, scenarios, trajectories
from .disturbances import ModelMismatch, PayloadSquareWave, SinusoidalDisturbance, ThesisDisturbance
from .dynamics import LumpedModel, RigidModel
from .errors import (
    DeltaRobotError,
    MissingExtraError,
    ScenarioError,
    SimulationDivergedError,
    SingularityError,
    UnreachableError,
)
from .kinematics import (
    Singularity,
    classify_singularity,
    forward_kinematics,
    inverse_kinematics,
    jacobian,
    jacobian_dot,
    kinematic_state,
    passive_angles,
    singularity_measures,
    thesis_jacobians,
)
from .references import JointReference, check_workspace, joint_reference
from .robot import DeltaRobot
from .scenarios import Scenario, load_scenario
from .sim import SimulationResult, simulate
from .trajectories import MotionLaw, Trajectory

__version__ = "0.1.0"

__all__ = [
    "DeltaRobot",
    "DeltaRobotError",
    "JointReference",
    "LumpedModel",
    "MissingExtraError",
    "ModelMismatch",
    "MotionLaw",
    "PayloadSquareWave",
    "RigidModel",
    "Scenario",
    "ScenarioError",
    "SimulationDivergedError",
    "SimulationResult",
    "Singularity",
    "SingularityError",
    "SinusoidalDisturbance",
    "ThesisDisturbance",
    "Trajectory",
    "UnreachableError",
    "__version__",
    "check_workspace",
    "classify_singularity",
    "control",
    "disturbances",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobian",
    "jacobian_dot",
    "joint_reference",
    "kinematic_state",
    "load_scenario",
    "metrics",
    "passive_angles",
    "presets",
    "references",
    "scenarios",
    "simulate",
    "singularity_measures",
    "thesis_jacobians",
    "trajectories",
]
