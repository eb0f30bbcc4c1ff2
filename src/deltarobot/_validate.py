"""The one set of validators for numbers at public boundaries.

Each returns the checked value as a plain Python ``float`` or ``int`` and raises
``error`` (``ValueError`` by default; scenarios pass :class:`~deltarobot.errors.ScenarioError`)
with a message that names the quantity, what is allowed and what was given, e.g.
``"Friction.viscous must be a finite number >= 0 N m s/rad, got -1"``. Booleans and
strings are never numbers here (``True`` is not 1 N m, ``"3"`` is not 3 s).
"""

from __future__ import annotations

import math
import numbers
from typing import Any


def _bound_text(low: float | None, high: float | None, low_open: bool, high_open: bool) -> str:
    if low is not None and high is not None:
        return f" in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    if low is not None:
        return f" {'>' if low_open else '>='} {low:g}"
    if high is not None:
        return f" {'<' if high_open else '<='} {high:g}"
    return ""


def is_real(value: Any) -> bool:
    """Whether ``value`` is a real number (NumPy scalars included), not a bool or a string."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def real(
    value: Any,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
    allow_inf: bool = False,
    error: type[Exception] = ValueError,
) -> float:
    """``value`` as a finite float within the bounds, or ``error`` naming ``name``.

    ``low_open`` / ``high_open`` make a bound strict (``> low``, ``< high``); ``allow_inf``
    admits +inf (a limit that is off).

    Raises
    ------
    error
        Not a real number, NaN, infinite (unless allowed) or out of bounds.
    """
    ok = is_real(value)
    x = float(value) if ok else math.nan
    ok = ok and (math.isfinite(x) or (allow_inf and x == math.inf))
    if ok and low is not None:
        ok = x > low if low_open else x >= low
    if ok and high is not None:
        ok = x < high if high_open else x <= high
    if not ok:
        what = "a number" if allow_inf else "a finite number"
        bound = _bound_text(low, high, low_open, high_open)
        raise error(f"{name} must be {what}{bound}{' ' + unit if unit else ''}, got {value!r}")
    return x


def positive(
    value: Any, name: str, *, unit: str = "", error: type[Exception] = ValueError
) -> float:
    """``value`` as a finite float > 0 (see :func:`real`)."""
    return real(value, name, low=0.0, low_open=True, unit=unit, error=error)


def nonnegative(
    value: Any, name: str, *, unit: str = "", error: type[Exception] = ValueError
) -> float:
    """``value`` as a finite float >= 0 (see :func:`real`)."""
    return real(value, name, low=0.0, unit=unit, error=error)


def integer(
    value: Any,
    name: str,
    *,
    low: int | None = None,
    high: int | None = None,
    error: type[Exception] = ValueError,
) -> int:
    """``value`` as an ``int`` within ``[low, high]`` (NumPy integers accepted, floats not).

    Raises
    ------
    error
        Not an integer (a bool or a float such as 2.0 included) or out of bounds.
    """
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    n = int(value) if ok else 0
    ok = ok and (low is None or n >= low) and (high is None or n <= high)
    if not ok:
        bound = _bound_text(low, high, False, False)
        raise error(f"{name} must be an integer{bound}, got {value!r}")
    return n
