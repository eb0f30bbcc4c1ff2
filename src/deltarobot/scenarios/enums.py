"""The named choices of a scenario: plant, controller model, control mode and delay
compensation."""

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


class DelayCompensation(Enum):
    """What a sampled controller does about its known measurement delay ``sensor.delay``."""

    NONE = "none"
    """Nothing: it compares the delayed measurement with today's reference."""
    ALIGN = "align"
    """It shifts the delayed measurement by the reference's motion over the delay:
    ``q̂ = q_meas + q_d(t) - q_d(t - D)`` (and the same for the rates), i.e. it assumes
    the tracking error has not changed over the delay."""
