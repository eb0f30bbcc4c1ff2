"""Uncertain parameters of a Monte Carlo study: the ``--vary`` keys and their grammar.

Grammar
-------
Each ``--vary`` option is ``KEY=SPREAD`` with ``SPREAD`` one of

* ``X`` — the key's default spread of size ``X`` (below);
* ``A:B`` — uniform on ``[A, B]``, in the key's own units.

Numbers may be written with ``pi``: ``pi``, ``pi/2``, ``0.5*pi``, ``-pi``.

=====================  =======  ====================================================
key                    unit     ``X`` means
=====================  =======  ====================================================
``mass_scale``         factor   plant masses × U(m(1 - X), m(1 + X)), m the nominal
                                factor of the scenario's ``[mismatch]`` (X < 1)
``inertia_scale``      factor   the same on the motor inertia (X < 1)
``damping_scale``      factor   the same on the joint viscous damping (X <= 1)
``payload``            kg       extra platform mass U(0, X) that the controller does
                                not know (``[mismatch] payload``)
``disturbance_scale``  factor   §5.8 disturbance amplitude × U(d(1 - X), d(1 + X)),
                                d the scenario's ``thesis_scale`` (X <= 1)
``disturbance_phase``  rad      a phase offset U(-X, X) on every sinusoid of every
                                joint, drawn independently
``initial_error``      rad      initial joint error N(0, X²), each joint on its own
                                (the robot starts at rest off the reference)
``noise_q``            rad      sensor noise std X on the angles, a fresh noise
                                realisation per run (sampled controllers only)
``noise_dq``           rad/s    the same on the rates
``coulomb_friction``   N m      the plant's Coulomb friction U(0, X) at every joint,
                                unknown to the controller (``[friction] coulomb``)
``drive_stiffness``    factor   the gear stiffness × U(1 - X, 1 + X) (X < 1); A:B the
                                factor in [A, B] (``[drive] stiffness``)
``drive_backlash``     rad      the gear's total play U(0, X), link side; A:B
                                U(A, B) (``[drive] backlash``; 1 arcmin = pi/10800)
``delay_cycles``       cycles   integer: measurement delay U{0, …, X} control periods;
                                A:B U{A, …, B} (``[sensor] delay`` = cycles × period)
``encoder_counts``     counts   integer: exactly X counts per motor revolution; A:B
                                U{A, …, B} (``[drive] encoder_counts``; 0 exact)
``current_bandwidth``  factor   the current loop's bandwidth × U(1 - X, 1 + X) (X < 1);
                                A:B the factor in [A, B] (``[drive] current_bandwidth``)
=====================  =======  ====================================================

The ``drive_*``, ``encoder_counts`` and ``current_bandwidth`` keys change the scenario's
``[drive]`` and need a real drive (not ``preset = "ideal"``); ``delay_cycles`` needs a
sampled controller. Integer keys draw whole numbers, each value of the range equally
likely, and their bounds must be whole numbers.

The drawing of the values is :mod:`.sampling`'s.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

from .errors import StudyError, check_list


class Form(Enum):
    """How a key's value is drawn."""

    RELATIVE = "relative"  # X: nominal × U(1 - X, 1 + X)
    ZERO_TO = "zero-to"  # X: U(0, X)
    SYMMETRIC = "symmetric"  # X: U(-X, X)
    NORMAL = "normal"  # X: N(0, X²)
    FIXED = "fixed"  # X: exactly X
    UNIFORM = "uniform"  # A:B: U(A, B)


@dataclass(frozen=True)
class VaryKey:
    """What one ``--vary`` key changes, its unit and the meaning of a bare ``X``."""

    name: str
    key_id: int  # stream number: never renumber (it would change every study's samples)
    unit: str
    form: Form
    lower: str  # what a range A:B allows: "positive", "nonnegative" or "any"
    spread_below_one: bool = False  # a relative X must be < 1 (else <= 1)
    integer: bool = False  # draws whole numbers; X, A and B must be whole
    drive: bool = False  # changes the scenario's [drive]: needs a real drive


#: The keys ``--vary`` accepts, in the order of the results' columns.
KEYS: dict[str, VaryKey] = {
    k.name: k
    for k in (
        VaryKey("mass_scale", 0, "factor", Form.RELATIVE, "positive", True),
        VaryKey("inertia_scale", 1, "factor", Form.RELATIVE, "positive", True),
        VaryKey("damping_scale", 2, "factor", Form.RELATIVE, "nonnegative"),
        VaryKey("payload", 3, "kg", Form.ZERO_TO, "nonnegative"),
        VaryKey("disturbance_scale", 4, "factor", Form.RELATIVE, "nonnegative"),
        VaryKey("disturbance_phase", 5, "rad", Form.SYMMETRIC, "any"),
        VaryKey("initial_error", 6, "rad", Form.NORMAL, "any"),
        VaryKey("noise_q", 7, "rad", Form.FIXED, "nonnegative"),
        VaryKey("noise_dq", 8, "rad/s", Form.FIXED, "nonnegative"),
        VaryKey("coulomb_friction", 9, "N m", Form.ZERO_TO, "nonnegative"),
        VaryKey("drive_stiffness", 10, "factor", Form.RELATIVE, "positive", True, drive=True),
        VaryKey("drive_backlash", 11, "rad", Form.ZERO_TO, "nonnegative", drive=True),
        VaryKey("delay_cycles", 12, "cycles", Form.ZERO_TO, "nonnegative", integer=True),
        VaryKey(
            "encoder_counts", 13, "counts", Form.FIXED, "nonnegative", integer=True, drive=True
        ),
        VaryKey("current_bandwidth", 14, "factor", Form.RELATIVE, "positive", True, drive=True),
    )
}

#: the keys that change the scenario's ``[drive]``
DRIVE_KEYS: tuple[str, ...] = tuple(k for k, v in KEYS.items() if v.drive)

VARY_KEYS: tuple[str, ...] = tuple(KEYS)


@dataclass(frozen=True)
class VarySpec:
    """One parsed ``--vary KEY=SPREAD``: ``form`` with ``low``/``high`` (or ``spread``)."""

    key: str
    form: Form
    spread: float = 0.0  # X of the bare form
    low: float = 0.0  # A of A:B
    high: float = 0.0  # B of A:B

    @property
    def text(self) -> str:
        """The option as a user would write it."""
        num = _whole if KEYS[self.key].integer else repr
        if self.form is Form.UNIFORM:
            return f"{self.key}={num(self.low)}:{num(self.high)}"
        return f"{self.key}={num(self.spread)}"


def _whole(value: float) -> str:
    return str(int(value))


_OPS = {ast.Mult: operator.mul, ast.Div: operator.truediv}


def parse_number(text: str, what: str = "value") -> float:
    """A finite number, possibly written with ``pi`` (``pi/2``, ``0.5*pi``, ``-pi``).

    Raises
    ------
    StudyError
        ``text`` is not such a number; the message names ``what``.
    """

    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            if isinstance(node.value, bool):
                raise ValueError
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return float(_OPS[type(node.op)](ev(node.left), ev(node.right)))
        raise ValueError

    try:
        value = ev(ast.parse(text.strip(), mode="eval").body)
    except (SyntaxError, ValueError, ZeroDivisionError, RecursionError):
        value = math.nan
    if not math.isfinite(value):
        raise StudyError(
            f"{what}: {text!r} is not a finite number (write e.g. 0.2, 1e-4, pi/2, 0.5*pi)"
        )
    return value


def parse_vary(items: Iterable[str]) -> tuple[VarySpec, ...]:
    """Parse ``--vary`` options (``KEY=X`` or ``KEY=A:B``, see the module docstring).

    Returns
    -------
    tuple of VarySpec, in the canonical order of :data:`VARY_KEYS`.

    Raises
    ------
    StudyError
        Bad syntax, an unknown or repeated key, or a spread outside the key's range;
        the message names the key and what is allowed.
    """
    check_list(items, "vary", "['mass_scale=0.1']")
    specs: dict[str, VarySpec] = {}
    for item in items:
        if not isinstance(item, str) or "=" not in item:
            raise StudyError(
                f"--vary {item!r}: expected KEY=SPREAD (KEY=X or KEY=A:B), "
                f"KEY one of {', '.join(VARY_KEYS)}"
            )
        key, _, value = (s.strip() for s in item.partition("="))
        if key not in KEYS:
            raise StudyError(f"--vary: unknown key {key!r}; allowed keys: {', '.join(VARY_KEYS)}")
        if key in specs:
            raise StudyError(f"--vary: key {key!r} is given twice")
        specs[key] = _parse_one(KEYS[key], value)
    return tuple(specs[k] for k in VARY_KEYS if k in specs)


def _parse_one(info: VaryKey, value: str) -> VarySpec:
    key = info.name
    parts = value.split(":")
    if len(parts) == 2:
        low = parse_number(parts[0], f"--vary {key} lower bound")
        high = parse_number(parts[1], f"--vary {key} upper bound")
        if not low <= high:
            raise StudyError(f"--vary {key}={value}: the range A:B needs A <= B")
        if (info.lower == "positive" and not low > 0) or (
            info.lower == "nonnegative" and not low >= 0
        ):
            need = "> 0" if info.lower == "positive" else ">= 0"
            raise StudyError(f"--vary {key}={value}: values of {key} must be {need} {info.unit}")
        if info.integer:
            _check_whole(info, value, low, high)
        return VarySpec(key, Form.UNIFORM, low=low, high=high)
    if len(parts) != 1 or not value:
        raise StudyError(f"--vary {key}={value!r}: expected X or A:B ({info.unit})")
    x = parse_number(value, f"--vary {key}")
    if x < 0:
        raise StudyError(f"--vary {key}={value}: the spread X must be >= 0, got {x:g}")
    if info.integer:
        _check_whole(info, value, x)
    if info.form is Form.RELATIVE and (x >= 1.0 if info.spread_below_one else x > 1.0):
        bound, keep = ("< 1", "> 0") if info.spread_below_one else ("<= 1", ">= 0")
        raise StudyError(
            f"--vary {key}={value}: the relative spread X must be {bound} (the factor "
            f"1 ± X must stay {keep}); use a range A:B for other values"
        )
    return VarySpec(key, info.form, spread=x)


def _check_whole(info: VaryKey, value: str, *numbers: float) -> None:
    if any(v != math.floor(v) or abs(v) > 2**53 for v in numbers):
        raise StudyError(
            f"--vary {info.name}={value}: {info.name} takes whole numbers of {info.unit} "
            "(X, or a range A:B of whole numbers)"
        )


def describe(specs: Sequence[VarySpec]) -> list[dict[str, Any]]:
    """``specs`` as JSON-ready dictionaries (for ``study.json``)."""
    return [{"key": s.key, "text": s.text, "form": s.form.value} for s in specs]


def spec_texts(specs: Sequence[VarySpec]) -> list[str]:
    """The options that :func:`parse_vary` turns back into ``specs``."""
    return [s.text for s in specs]


def vary_help() -> str:
    """One-line summary of the keys for the CLI's help (integer keys marked)."""
    return ", ".join(f"{k} [{'integer ' if v.integer else ''}{v.unit}]" for k, v in KEYS.items())
