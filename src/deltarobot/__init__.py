"""deltarobot: model, simulate and control 3-DOF Delta parallel robots.

The public API is what ``__all__`` lists; everything is in SI units and radians.
"""

from . import presets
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
from .robot import DeltaRobot

__version__ = "0.1.0"

__all__ = [
    "DeltaRobot",
    "DeltaRobotError",
    "LumpedModel",
    "MissingExtraError",
    "RigidModel",
    "ScenarioError",
    "SimulationDivergedError",
    "Singularity",
    "SingularityError",
    "UnreachableError",
    "__version__",
    "classify_singularity",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobian",
    "jacobian_dot",
    "kinematic_state",
    "passive_angles",
    "presets",
    "singularity_measures",
    "thesis_jacobians",
]
