"""The search box of ``tune`` and ``sweep``: its bounds, and a best point on its edge.

A best point on the edge of the box (a tuned gain at its bound, a swept gain at the
grid's first or last value) says that the optimum may lie outside: :func:`edge_keys` and
:func:`grid_edges` find such keys, :func:`edge_warning` says so (a
:class:`~deltarobot.errors.ResultWarning`) and returns the text for the report.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import ResultWarning
from .errors import StudyError
from .sampling import parse_number

#: a tuned gain within this fraction of the box's width (in log) of a bound is on the edge
EDGE_FRACTION = 0.01


def parse_bounds(items: Sequence[str]) -> dict[str, tuple[float, float]]:
    """``KEY=A:B`` options (``0 < A < B``) as a dictionary.

    Raises
    ------
    StudyError
        Bad syntax, a repeated key, or bounds that are not ``0 < A < B``.
    """
    out: dict[str, tuple[float, float]] = {}
    for item in items:
        key, sep, spec = (s.strip() for s in item.partition("="))
        parts = spec.split(":")
        if not sep or len(parts) != 2:
            raise StudyError(f"--bounds {item!r}: expected KEY=A:B with 0 < A < B")
        a = parse_number(parts[0], f"--bounds {key} lower")
        b = parse_number(parts[1], f"--bounds {key} upper")
        if not 0 < a < b:
            raise StudyError(
                f"--bounds {key}={spec}: need 0 < A < B (the search is over log-gains)"
            )
        if key in out:
            raise StudyError(f"--bounds: key {key!r} is given twice")
        out[key] = (a, b)
    return out


def edge_keys(best: Mapping[str, float], box: Mapping[str, Sequence[float]]) -> list[str]:
    """``"k_s = 8.847 at its upper bound 8.85"`` for each key of ``best`` whose value lies
    within :data:`EDGE_FRACTION` of the log-width of its bounds ``box[key] = (A, B)``."""
    out = []
    for key, (a, b) in box.items():
        g = best[key]
        margin = EDGE_FRACTION * math.log(b / a)
        for side, bound in (("lower", a), ("upper", b)):
            if abs(math.log(g / bound)) <= margin:
                out.append(f"{key} = {g:.4g} at its {side} bound {bound:.4g}")
    return out


def grid_edges(axes: Sequence[Any], best: Mapping[str, float]) -> list[str]:
    """``"k_s = 8 at the grid's last value"`` for each axis (``.key``, ``.values``) of three
    values or more whose best value is its first or last."""
    out = []
    for axis in axes:
        values = sorted(axis.values)
        if len(values) >= 3 and best[axis.key] in (values[0], values[-1]):
            end = "first" if best[axis.key] == values[0] else "last"
            out.append(f"{axis.key} = {best[axis.key]:.4g} at the grid's {end} value")
    return out


def edge_warning(study: str, edges: Sequence[str], widen: str) -> str | None:
    """Warn (:class:`ResultWarning`) that the best point of ``study`` (``"tune"``,
    ``"sweep"``) lies on the edge of its search box, and return the text; None when
    ``edges`` is empty."""
    if not edges:
        return None
    text = (
        f"the best point of the {study} lies on the edge of its search box "
        f"({'; '.join(edges)}): the optimum may lie outside it; widen {widen} and run again"
    )
    warnings.warn(text, ResultWarning, stacklevel=3)
    return text
