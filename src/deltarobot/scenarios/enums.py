"""The named choices of a scenario: plant, controller model and control mode."""

from __future__ import annotations

from enum import Enum


class PlantKind(Enum):
    """Which model plays the robot."""

    RIGID = "rigid"
    LUMPED = "lumped"
    MUJOCO = "mujoco"


class ControllerModel(Enum):
    """Which model the controller uses for M0, C0, G0."""

    LUMPED = "lumped"
    LUMPED_FROZEN = "lumped-frozen"  # appendix D: frozen at the first reference pose
    RIGID = "rigid"


class ControlMode(Enum):
    """How the control law is run (see :mod:`deltarobot.sim`)."""

    CONTINUOUS = "continuous"
    SAMPLED = "sampled"
