"""deltarobot: model, simulate and control 3-DOF Delta parallel robots.

The public API is what ``__all__`` lists; everything is in SI units and radians.
"""

from . import (
    control,
    disturbances,
    metrics,
    presets,
    references,
    scenarios,
    trajectories,
    workspace,
)
from .control import (
    ANFTSMC,
    CSMC,
    RNFTSMC,
    ComputedTorque,
    Controller,
    PDGravity,
    ReferenceSample,
    Switching,
)
from .disturbances import ModelMismatch, PayloadSquareWave, SinusoidalDisturbance, ThesisDisturbance
from .drive import DRIVE_NAMES, Drive, drive_preset
from .dynamics import (
    ConstantLumpedModel,
    DCMotor,
    Friction,
    LumpedModel,
    RigidModel,
    motor_preset,
)
from .errors import (
    DeltaRobotError,
    InvalidInputError,
    MissingExtraError,
    ResourceError,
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
from .plants.mujoco import MujocoPlant
from .plants.validation import validate_against_rigid
from .references import JointReference, check_workspace, joint_reference
from .robot import DeltaRobot
from .scenarios import Scenario, load_scenario
from .sim import SimulationResult, simulate
from .sim.result import load_run
from .trajectories import MotionLaw, Trajectory

__version__ = "0.1.0"

__all__ = [
    "ANFTSMC",
    "CSMC",
    "DRIVE_NAMES",
    "RNFTSMC",
    "ComputedTorque",
    "ConstantLumpedModel",
    "Controller",
    "DCMotor",
    "DeltaRobot",
    "DeltaRobotError",
    "Drive",
    "Friction",
    "InvalidInputError",
    "JointReference",
    "LumpedModel",
    "MissingExtraError",
    "ModelMismatch",
    "MotionLaw",
    "MujocoPlant",
    "PDGravity",
    "PayloadSquareWave",
    "ReferenceSample",
    "ResourceError",
    "RigidModel",
    "Scenario",
    "ScenarioError",
    "SimulationDivergedError",
    "SimulationResult",
    "Singularity",
    "SingularityError",
    "SinusoidalDisturbance",
    "Switching",
    "ThesisDisturbance",
    "Trajectory",
    "UnreachableError",
    "__version__",
    "check_workspace",
    "classify_singularity",
    "control",
    "disturbances",
    "drive_preset",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobian",
    "jacobian_dot",
    "joint_reference",
    "kinematic_state",
    "load_run",
    "load_scenario",
    "metrics",
    "motor_preset",
    "passive_angles",
    "presets",
    "references",
    "scenarios",
    "simulate",
    "singularity_measures",
    "thesis_jacobians",
    "trajectories",
    "validate_against_rigid",
    "workspace",
]
