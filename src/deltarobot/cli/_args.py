"""The argparse converters of every command, built on :mod:`deltarobot._validate`.

Each turns the text of an option into a checked number or raises
:class:`argparse.ArgumentTypeError`, which argparse reports as
``argument --fps: must be a finite number > 0, got 0.0`` and exits with status 2.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

from .. import _validate
from ..metrics import T_STEADY


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def _checked(check: Callable[[], float | int]) -> float | int:
    try:
        return check()
    except ValueError as exc:  # "{name} must be ...": the option's name is argparse's prefix
        raise argparse.ArgumentTypeError(str(exc).strip()) from None


def float_above(low: float) -> Callable[[str], float]:
    """A converter to a finite float > ``low``."""

    def convert(text: str) -> float:
        value = _float(text)
        return float(_checked(lambda: _validate.real(value, "", low=low, low_open=True)))

    convert.__name__ = f"number_above_{low:g}"
    return convert


def finite_float(text: str) -> float:
    """A finite number (a position, a time)."""
    value = _float(text)
    return float(_checked(lambda: _validate.real(value, "")))


def positive_float(text: str) -> float:
    """A finite number > 0 (a length, a duration, a rate)."""
    value = _float(text)
    return float(_checked(lambda: _validate.positive(value, "")))


def nonnegative_float(text: str) -> float:
    """A finite number >= 0."""
    value = _float(text)
    return float(_checked(lambda: _validate.nonnegative(value, "")))


def int_at_least(low: int) -> Callable[[str], int]:
    """A converter to an integer >= ``low``."""

    def convert(text: str) -> int:
        value = _int(text)
        return int(_checked(lambda: _validate.integer(value, "", low=low)))

    convert.__name__ = f"integer_from_{low}"
    return convert


#: an integer >= 1 (a count of runs, of samples)
positive_int = int_at_least(1)


def steady_duration(text: str) -> float:
    """``--duration``: a number of seconds long enough for the steady-state metrics."""
    value = _float(text)
    try:
        return _validate.real(value, "", low=T_STEADY, low_open=True)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--duration {text}: the metrics are over t >= {T_STEADY:g} s, so run longer than "
            f"that (e.g. {T_STEADY + 1:g})"
        ) from None
