"""The error a malformed study definition raises."""

from __future__ import annotations

from typing import Any

from .._validate import integer
from ..errors import DeltaRobotError


class StudyError(DeltaRobotError, ValueError):
    """A study definition (``--vary``, ``--grid``, bounds, output folder) is malformed.

    The message names the bad key or value and what is allowed.
    """


def study_seed(seed: Any) -> int:
    """``seed`` as a study seed: a whole number >= 0 (``1.5``, ``2.0``, ``True`` refused).

    Raises
    ------
    StudyError
        Not an integer, or negative.
    """
    return integer(seed, "the study seed (--seed)", low=0, error=StudyError)


def check_list(value: Any, name: str, example: str) -> None:
    """Refuse a single string where a list of strings is expected (it would be read
    character by character).

    Raises
    ------
    StudyError
        ``value`` is a ``str`` (or bytes); the message says to pass a list.
    """
    if isinstance(value, str | bytes):
        raise StudyError(
            f"{name} must be a list of strings, e.g. {name}={example}, not the single "
            f"string {value!r}; wrap it in a list"
        )
