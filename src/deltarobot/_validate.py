"""The one set of validators for numbers at public boundaries.

Each returns the checked value as a plain Python ``float`` or ``int`` and raises
``error`` (``ValueError`` by default; scenarios pass :class:`~deltarobot.errors.ScenarioError`)
with a message that names the quantity, what is allowed and what was given, e.g.
``"Friction.viscous must be a finite number >= 0 N m s/rad, got -1"``. Booleans and
strings are never numbers here (``True`` is not 1 N m, ``"3"`` is not 3 s).

:func:`check_fields` checks the fields of a record from a small declaration table
(``field | rule | unit``); the class decorator :func:`checked` makes it the record's
``__post_init__``.
"""

from __future__ import annotations

import functools
import math
import numbers
import re
from collections.abc import Callable
from typing import Any, TypeVar

T = TypeVar("T", bound=type)


def _number_text(x: float) -> str:
    return str(x) if isinstance(x, int) else f"{x:g}"


def _bound_text(low: float | None, high: float | None, low_open: bool, high_open: bool) -> str:
    lo = None if low is None else _number_text(low)
    hi = None if high is None else _number_text(high)
    if lo is not None and hi is not None:
        return f" in {'(' if low_open else '['}{lo}, {hi}{')' if high_open else ']'}"
    if lo is not None:
        return f" {'>' if low_open else '>='} {lo}"
    if hi is not None:
        return f" {'<' if high_open else '<='} {hi}"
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


def table_rows(text: str, columns: int, title: str) -> list[tuple[str, ...]]:
    """The rows of a declaration table: one a non-blank line, ``columns`` cells split at ``|``.

    Cells are stripped; a cell ``–`` or ``-`` is empty. The last cell may hold ``|``.

    Raises
    ------
    ValueError
        A line with fewer cells (the message names ``title`` and the line).
    """
    rows = []
    for line in text.strip().splitlines():
        if not line.strip():
            continue
        cells = tuple(c.strip() for c in line.split("|", columns - 1))
        if len(cells) != columns:
            raise ValueError(f"{title}: {line.strip()!r} should have {columns} cells split by |")
        rows.append(tuple("" if c in ("–", "-") else c for c in cells))
    return rows


_NUMBER = r"([-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?)"
_RULE = re.compile(
    rf"(?P<kind>real|integer)?\s*"
    rf"(?:(?P<op>>=|>|<=|<)\s*{_NUMBER}"
    rf"|in\s*(?P<open>[\[(])\s*{_NUMBER}\s*,\s*{_NUMBER}\s*(?P<close>[\])]))?"
    rf"(?P<none>\s+or None)?"
)


@functools.cache
def _field_rules(table: str) -> tuple[tuple[str, bool, bool, dict[str, Any]], ...]:
    """``(field, integer?, None allowed?, bounds and unit)`` of each line of ``table``."""
    rules = []
    for name, rule, unit in table_rows(table, 3, "field checks"):
        m = _RULE.fullmatch(rule)
        if m is None or not rule:
            raise ValueError(f"field checks: {name}: cannot read the rule {rule!r}")
        is_int = m["kind"] == "integer"
        if is_int and unit:
            raise ValueError(f"field checks: {name}: an integer takes no unit")
        kw: dict[str, Any] = {} if is_int else {"unit": unit}
        op, x = m["op"], m[3]
        if op is not None:
            bound = int(x) if is_int else float(x)
            kw["low" if op[0] == ">" else "high"] = bound
            if not is_int and op in (">", "<"):
                kw["low_open" if op == ">" else "high_open"] = True
            elif is_int and op in (">", "<"):
                raise ValueError(f"field checks: {name}: write integer bounds with >= or <=")
        elif m["open"] is not None:
            if is_int:
                raise ValueError(f"field checks: {name}: write integer bounds with >= or <=")
            kw.update(low=float(m[5]), high=float(m[6]))
            kw.update(low_open=m["open"] == "(", high_open=m["close"] == ")")
        rules.append((name, is_int, m["none"] is not None, kw))
    return tuple(rules)


def check_fields(
    obj: Any,
    table: str,
    *,
    label: str = "{owner}.{field}",
    error: type[Exception] = ValueError,
    store: bool = True,
) -> None:
    """Check the fields of ``obj`` (a frozen dataclass) that ``table`` declares.

    ``table`` has one line a field, ``field | rule | unit`` (``–`` for no unit); a rule
    is ``real`` (any finite number), a bound ``> 0``, ``>= 0``, ``< 1``, ``<= 1``, a
    range ``in [0, 1)`` (brackets closed, parentheses open), each optionally after
    ``integer`` (bounds then with ``>=`` / ``<=``), and ``or None`` admits ``None``.
    Each field is checked by :func:`real` or :func:`integer` under the name ``label``
    (``{owner}`` the class name, ``{field}`` the field) and, with ``store``, written back
    as the plain ``float`` / ``int`` they return.

    Raises
    ------
    error
        The first field outside its rule, with the message of :func:`real` /
        :func:`integer` (``"Friction.viscous must be a finite number >= 0 N m s/rad,
        got -1"``).
    ValueError
        A table line that cannot be read.
    """
    owner = type(obj).__name__
    for name, is_int, optional, kw in _field_rules(table):
        value = getattr(obj, name)
        if optional and value is None:
            continue
        what = label.format(owner=owner, field=name)
        checked = (integer if is_int else real)(value, what, error=error, **kw)
        if store:
            object.__setattr__(obj, name, checked)


def checked(
    table: str,
    *,
    label: str = "{owner}.{field}",
    error: type[Exception] = ValueError,
    store: bool = True,
) -> Callable[[T], T]:
    """Class decorator: the dataclass checks its fields by ``table`` when built.

    Put it under ``@dataclass`` (it must give the class its ``__post_init__`` first)::

        @dataclass(frozen=True)
        @checked('''
            mass   | >= 0 | kg
            period | > 0  | s
        ''')
        class Payload:
            mass: float
            period: float

    The arguments are those of :func:`check_fields`; a ``__post_init__`` the class
    defines itself runs after the checks. A malformed ``table`` raises ``ValueError``
    here, at the class definition.
    """
    _field_rules(table)

    def decorate(cls: T) -> T:
        own = cls.__dict__.get("__post_init__")

        def __post_init__(self: Any) -> None:
            check_fields(self, table, label=label, error=error, store=store)
            if own is not None:
                own(self)

        __post_init__.__qualname__ = f"{cls.__qualname__}.__post_init__"
        cls.__post_init__ = __post_init__  # type: ignore[attr-defined]
        return cls

    return decorate
