"""Exceptions raised by deltarobot.

Every error a user can provoke derives from :class:`DeltaRobotError`, and the
built-in base classes keep ``except ValueError`` working where it reads naturally.
"""

from __future__ import annotations


class DeltaRobotError(Exception):
    """Base class of every deltarobot error."""


class InvalidInputError(DeltaRobotError, ValueError):
    """An argument of a public function has the wrong type, shape or value (a NaN, a
    complex number, a string where a number belongs); the message names it."""


class UnreachableError(DeltaRobotError, ValueError):
    """A Cartesian point (or a set of joint angles) lies outside the workspace."""


class SingularityError(DeltaRobotError, ArithmeticError):
    """A matrix that must be inverted is singular or too close to it."""


class SimulationDivergedError(DeltaRobotError, RuntimeError):
    """A simulation produced non-finite or runaway states."""


class ScenarioError(DeltaRobotError, ValueError):
    """A scenario file or dictionary is malformed."""


class MissingExtraError(DeltaRobotError, ImportError):
    """An optional dependency is needed; the message names the extra to install."""


class ResourceError(DeltaRobotError, MemoryError):
    """A run or a study would need more memory than the budget (``deltarobot.budget``)."""


class ResultWarning(UserWarning):
    """A result that holds but needs a second look: a run at its torque limit after the
    start, a tuned or swept best point on the edge of its search box."""
