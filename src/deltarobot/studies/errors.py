"""The error a malformed study definition raises."""

from __future__ import annotations

from ..errors import DeltaRobotError


class StudyError(DeltaRobotError, ValueError):
    """A study definition (``--vary``, ``--grid``, bounds, output folder) is malformed.

    The message names the bad key or value and what is allowed.
    """
