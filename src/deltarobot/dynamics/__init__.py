"""Dynamic models of the Delta robot: the thesis's lumped model and an exact rigid one."""

from .base import AnalyticModel
from .lumped import LumpedModel
from .rigid import RigidModel

__all__ = ["AnalyticModel", "LumpedModel", "RigidModel"]
