"""The argparse helpers of every command: :func:`add_command`, and the converters.

The converters, built on :mod:`deltarobot._validate`, each turn the text of an option
into a checked number or raise :class:`argparse.ArgumentTypeError`, which argparse
reports as ``argument --fps: must be a finite number > 0, got 0.0`` and exits with
status 2.
"""

from __future__ import annotations

import argparse
import inspect
import math
import sys
import textwrap
from collections.abc import Callable
from typing import Any

from .. import _validate, presets
from ..metrics import T_STEADY


class HelpFormatter(argparse.HelpFormatter):
    """argparse's help reflowed without breaking at hyphens: ``--no-safeguard`` and
    ``thesis-circle-drive`` stay whole on one line."""

    def _split_lines(self, text: str, width: int) -> list[str]:
        return textwrap.wrap(" ".join(text.split()), width, break_on_hyphens=False)

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return textwrap.fill(
            " ".join(text.split()), width, initial_indent=indent, subsequent_indent=indent,
            break_on_hyphens=False,
        )  # fmt: skip


def add_command(
    sub: Any, name: str, func: Callable[[argparse.Namespace], int], **defaults: Any
) -> argparse.ArgumentParser:
    """Add the sub-command ``name``, run by ``func(args)``, and return its parser.

    The first paragraph of ``func``'s docstring is the command's help in the list of
    commands, written as argparse writes its own (lower case, no full stop); the rest is
    its description, reflowed by argparse. ``defaults`` are set beside ``func``.
    """
    summary, _, description = inspect.cleandoc(func.__doc__ or "").partition("\n\n")
    parser = sub.add_parser(
        name,
        help=" ".join(summary.split()),
        description=" ".join(description.split()) or None,
        formatter_class=HelpFormatter,
    )
    parser.set_defaults(func=func, **defaults)
    return parser


def add_list_option(
    parser: argparse.ArgumentParser, flag: str, metavar: str, **kwargs: Any
) -> None:
    """A repeatable option ``flag METAVAR``: its values in a list, empty when not given."""
    parser.add_argument(flag, action="append", default=[], metavar=metavar, **kwargs)


def add_preset_option(parser: argparse.ArgumentParser, *, out: bool = False) -> None:
    """``--preset NAME``, the robot of a command that takes no scenario; with ``out``,
    also the folder it writes into (``--out DIR``, required)."""
    parser.add_argument(
        "--preset", choices=presets.NAMES, default="thesis", help="robot (default thesis)"
    )
    if out:
        parser.add_argument("--out", metavar="DIR", required=True, help="output directory")


def _float(text: str) -> float:
    """``text`` as a finite float: NaN, infinity and numbers beyond a float's range
    (``1e400``, which ``float`` reads as infinity) are refused as such."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if math.isnan(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number (it is NaN)")
    if math.isinf(value):
        word = text.strip().lstrip("+-").lower()
        why = "" if word in ("inf", "infinity") else f" (beyond the largest float, {_MAX:.3g})"
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number{why}")
    return value


_MAX = sys.float_info.max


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


def float_within(low: float, high: float, *, low_open: bool = False) -> Callable[[str], float]:
    """A converter to a finite float in ``[low, high]`` (``(low, high]`` with ``low_open``;
    argparse names the option)."""

    def convert(text: str) -> float:
        value = _float(text)
        return float(
            _checked(lambda: _validate.real(value, "", low=low, high=high, low_open=low_open))
        )

    convert.__name__ = "number"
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


def int_within(low: int, high: int) -> Callable[[str], int]:
    """A converter to an integer in ``[low, high]``."""

    def convert(text: str) -> int:
        value = _int(text)
        return int(_checked(lambda: _validate.integer(value, "", low=low, high=high)))

    convert.__name__ = f"integer_from_{low}_to_{high}"
    return convert


#: an integer >= 1 (a count of runs, of samples)
positive_int = int_at_least(1)


def steady_duration(text: str) -> float:
    """``--duration``: a number of seconds long enough for the steady-state metrics."""
    value = _float(text)  # nan, inf and 1e400 are refused there as not finite
    try:
        return _validate.real(value, "", low=T_STEADY, low_open=True)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text} s is too short: the metrics are over t >= {T_STEADY:g} s, so run longer than "
            f"that (e.g. {T_STEADY + 1:g})"
        ) from None
