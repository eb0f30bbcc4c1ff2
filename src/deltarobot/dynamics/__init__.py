"""Dynamic models of the Delta robot: the thesis's lumped model (also frozen at one pose,
as in its appendix D), an exact rigid one, joint friction and DC-motor actuators."""

from .actuators import MOTOR_NAMES, DCMotor, DriveMode, motor_preset
from .base import AnalyticModel
from .constant import ConstantLumpedModel
from .friction import Friction
from .lumped import LumpedModel
from .rigid import RigidModel

__all__ = [
    "MOTOR_NAMES",
    "AnalyticModel",
    "ConstantLumpedModel",
    "DCMotor",
    "DriveMode",
    "Friction",
    "LumpedModel",
    "RigidModel",
    "motor_preset",
]
