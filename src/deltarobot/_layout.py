"""Named layouts of the float64 parameter vectors that the compiled kernels read.

A :class:`Layout` is declared once, as a small table that reads like the docs table, one
entry a line, ``name | unit | meaning`` (``–`` for no unit, ``name[n]`` for a block of
``n`` consecutive values)::

    PD = Layout("PD gains", '''
        kp[3] | N m/rad   | proportional
        kd[3] | N m s/rad | derivative
    ''')

(or as a list of :class:`Entry`). From that one declaration come

* the index constants the kernels use: ``NF_ALPHA, NF_BETA = NFTSM.indices("alpha",
  "beta")`` gives plain ``int`` module globals, which numba freezes into the compiled
  code as constants (no cost at run time);
* the vector itself: ``NFTSM.vector(alpha=2.0, ...)`` (every entry named once, a block
  from a scalar or its ``size`` values) and :meth:`Layout.fill` for a vector built in
  parts;
* the documentation table: :meth:`Layout.table` (markdown), which the docs embed and a
  test compares.

Layouts are declared in the kernel modules themselves (those with ``from .._jit import``),
whose source the numba cache key hashes, so that an edited layout recompiles its kernels.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._validate import table_rows

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Entry:
    """One entry of a :class:`Layout`: ``size`` consecutive values (1 for a scalar).

    ``unit`` is the SI unit as written in the docs ("" for a pure number or a code).
    """

    name: str
    unit: str
    meaning: str
    size: int = 1


def block(name: str, size: int, unit: str, meaning: str) -> Entry:
    """A block of ``size`` consecutive values (e.g. one gain per joint)."""
    return Entry(name, unit, meaning, size)


_NAME = re.compile(r"(\w+)(?:\[(\d+)\])?")


def parse_entries(title: str, text: str) -> tuple[Entry, ...]:
    """The entries of a table text: one a line, ``name | unit | meaning``.

    ``name[n]`` is a block of ``n`` values; a unit ``–`` (or ``-``, or nothing) is none.

    Raises
    ------
    ValueError
        A line without three cells, or a name that is not ``word`` or ``word[n]``.
    """
    entries = []
    for name, unit, meaning in table_rows(text, 3, title):
        m = _NAME.fullmatch(name)
        if m is None:
            raise ValueError(f"{title}: {name!r} is not a name or name[size]")
        entries.append(Entry(m[1], unit, meaning, int(m[2]) if m[2] else 1))
    return tuple(entries)


class Layout:
    """An ordered, named layout of a float64 vector.

    Parameters
    ----------
    title : str
        What the vector is (used in messages).
    entries : str, or sequence of Entry or (name, unit, meaning) tuples
        In vector order; names unique. A string is a table text (see
        :func:`parse_entries`).

    Raises
    ------
    ValueError
        A duplicate name, a block size below 1 or a malformed table line.

    Examples
    --------
    >>> PD = Layout("PD gains", '''
    ...     kp[3] | N m/rad   | proportional
    ...     kd[3] | N m s/rad | derivative
    ... ''')
    >>> PD_KP, PD_KD = PD.indices("kp", "kd")
    >>> (PD_KP, PD_KD, PD.size)
    (0, 3, 6)
    >>> PD.vector(kp=100.0, kd=(6.0, 6.0, 7.0)).tolist()
    [100.0, 100.0, 100.0, 6.0, 6.0, 7.0]
    """

    def __init__(self, title: str, entries: str | Iterable[Entry | tuple[str, str, str]]) -> None:
        self.title = title
        if isinstance(entries, str):
            items = parse_entries(title, entries)
        else:
            items = tuple(e if isinstance(e, Entry) else Entry(*e) for e in entries)
        offsets: dict[str, int] = {}
        at = 0
        for e in items:
            if e.name in offsets:
                raise ValueError(f"{title}: entry {e.name!r} is declared twice")
            if not (isinstance(e.size, int) and e.size >= 1):
                raise ValueError(f"{title}: entry {e.name!r} must have size >= 1, got {e.size!r}")
            offsets[e.name] = at
            at += e.size
        self.entries = items
        self._offsets = offsets
        self._sizes = {e.name: e.size for e in items}
        #: total length of the vector
        self.size = at

    def __repr__(self) -> str:
        return f"Layout({self.title!r}, {list(self.names)})"

    @property
    def names(self) -> tuple[str, ...]:
        """Entry names in vector order."""
        return tuple(e.name for e in self.entries)

    def _check_name(self, name: str) -> None:
        if name not in self._offsets:
            raise ValueError(
                f"{self.title} has no entry {name!r}; entries: {', '.join(self.names)}"
            )

    def offset(self, name: str) -> int:
        """Index of the first value of ``name``."""
        self._check_name(name)
        return self._offsets[name]

    def indices(self, *names: str) -> tuple[int, ...]:
        """The offsets of ``names``, for module constants: ``A, B = L.indices("a", "b")``."""
        return tuple(self.offset(n) for n in names)

    def slice(self, name: str) -> slice:
        """``vector[layout.slice(name)]`` is the entry's values."""
        start = self.offset(name)
        return slice(start, start + self._sizes[name])

    def zeros(self) -> FloatArray:
        """An all-zero vector of this layout."""
        return np.zeros(self.size)

    def fill(self, vector: FloatArray, **values: Any) -> FloatArray:
        """Write the named ``values`` into ``vector`` (others untouched); returns it.

        A block takes a scalar (the same value in each slot) or ``size`` values.

        Raises
        ------
        ValueError
            An unknown name, a block given the wrong number of values, or a vector of
            the wrong shape.
        """
        if vector.shape != (self.size,):
            raise ValueError(
                f"{self.title} vector must have shape ({self.size},), got {vector.shape}"
            )
        for name, value in values.items():
            self._check_name(name)
            size = self._sizes[name]
            arr = np.asarray(value, dtype=np.float64)
            if size == 1:
                if arr.ndim != 0:
                    raise ValueError(f"{self.title}.{name} takes one value, got shape {arr.shape}")
            elif arr.shape not in ((), (size,)):
                raise ValueError(
                    f"{self.title}.{name} takes 1 or {size} values, got shape {arr.shape}"
                )
            vector[self.slice(name)] = arr
        return vector

    def vector(self, **values: Any) -> FloatArray:
        """A new vector with every entry given by name (see :meth:`fill`).

        Raises
        ------
        ValueError
            An entry is missing or unknown, or a block has the wrong number of values.
        """
        missing = [n for n in self.names if n not in values]
        if missing:
            raise ValueError(f"{self.title} vector: missing {', '.join(missing)}")
        return self.fill(self.zeros(), **values)

    def unpack(self, vector: Sequence[float] | FloatArray) -> dict[str, Any]:
        """The entries of ``vector`` by name: a float for a scalar, a tuple for a block."""
        v = np.asarray(vector, dtype=np.float64)
        if v.shape != (self.size,):
            raise ValueError(f"{self.title} vector must have shape ({self.size},), got {v.shape}")
        out: dict[str, Any] = {}
        for e in self.entries:
            part = v[self.slice(e.name)]
            out[e.name] = float(part[0]) if e.size == 1 else tuple(float(x) for x in part)
        return out

    def table(self) -> str:
        """The layout as a markdown table (index, name, unit, meaning), one row per entry."""
        rows = ["| index | name | unit | meaning |", "|---|---|---|---|"]
        for e in self.entries:
            start = self._offsets[e.name]
            index = str(start) if e.size == 1 else f"{start}–{start + e.size - 1}"
            unit = e.unit if e.unit else "–"
            rows.append(f"| {index} | `{e.name}` | {unit} | {e.meaning} |")
        return "\n".join(rows) + "\n"
