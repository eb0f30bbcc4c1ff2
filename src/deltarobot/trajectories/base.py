"""What every trajectory shares: the protocol, the checks of its fields and times, and
the base classes that turn a closed form on checked times into ``evaluate``."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import real
from ..units import INCH

FloatArray = NDArray[np.float64]
PVA = tuple[FloatArray, FloatArray, FloatArray]
#: a field's check: ``check(value, "Class.field") -> value``
Check = Callable[[Any, str], Any]
_T = TypeVar("_T")

#: centre of the thesis circle, (0, 0, -30 in) [m]
THESIS_CENTER = (0.0, 0.0, -30.0 * INCH)


@runtime_checkable
class Trajectory(Protocol):
    """What the reference generator needs from a Cartesian trajectory."""

    @property
    def period(self) -> float | None:
        """Time after which the path repeats [s], or ``None``."""
        ...

    @property
    def duration(self) -> float | None:
        """Length of the interval ``[0, duration]`` on which it is defined [s], or ``None``."""
        ...

    def evaluate(self, t: ArrayLike) -> PVA:
        """Position [m], velocity [m/s], acceleration [m/s²], each (N, 3), at ``t`` (N,) [s]."""
        ...


# --------------------------------------------------------------------------- field checks


def checked(default: _T, check: Check) -> _T:
    """A dataclass field with ``default`` whose value ``check`` vets when it is built."""
    return dataclasses.field(default=default, metadata={"check": check})


def nonzero(value: Any, name: str) -> float:
    """``value`` as a finite float other than 0, or ``ValueError`` naming ``name``."""
    x = real(value, name)
    if x == 0.0:
        raise ValueError(f"{name} must be a finite number != 0, got {value!r}")
    return x


def vector3(value: Any, name: str) -> tuple[float, float, float]:
    """``value`` as 3 finite coordinates [m], or ``ValueError`` naming ``name``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 3 finite coordinates [m], got {value!r}") from None
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise ValueError(f"{name} must be 3 finite coordinates [m], got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def times(t: ArrayLike, owner: object, duration: float | None = None) -> FloatArray:
    """``t`` as a finite float array (N,) [s], inside ``[0, duration]`` if bounded."""
    name = f"{type(owner).__name__}.evaluate"
    arr = np.asarray(t, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name}: t must have shape (N,) [s], got shape {arr.shape}")
    if not np.isfinite(arr).all():
        i = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ValueError(f"{name}: t must be finite [s]; got {arr[i]} at index {i}")
    if duration is not None and arr.size:
        outside = (arr < 0.0) | (arr > duration)
        if outside.any():
            i = int(np.flatnonzero(outside)[0])
            raise ValueError(
                f"{name}: t must lie in [0, {duration:g}] s (the trajectory's duration); "
                f"got t={arr[i]:g} s at index {i}"
            )
    return arr


def stack(x: FloatArray, y: FloatArray, z: FloatArray) -> FloatArray:
    """The three coordinates, broadcast together, as (N, 3)."""
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


# --------------------------------------------------------------------------- base classes


class Curve:
    """Base of the built-in trajectories (frozen dataclasses).

    Each field declares its check ``check(value, "Class.field") -> value`` with
    :func:`checked`; the checks run in field order when the trajectory is built (the
    checked value is stored). A subclass gives ``_pva(t)``, the closed form on checked
    times.
    """

    @property
    def duration(self) -> float | None:
        """Defined for every ``t`` unless a subclass bounds it."""
        return None

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):  # type: ignore[arg-type]
            check = field.metadata["check"]
            value = check(getattr(self, field.name), f"{type(self).__name__}.{field.name}")
            object.__setattr__(self, field.name, value)

    def evaluate(self, t: ArrayLike) -> PVA:
        """Position [m], velocity [m/s] and acceleration [m/s²], each (N, 3), at ``t`` (N,) [s].

        Raises
        ------
        ValueError
            ``t`` is not a finite 1-D array, or lies outside ``[0, duration]`` for a
            bounded trajectory.
        """
        return self._pva(times(t, self, self.duration))

    def _pva(self, t: FloatArray) -> PVA:
        raise NotImplementedError


class Periodic(Curve):
    """A trajectory that repeats at ``frequency`` [Hz] and is defined for every ``t``."""

    frequency: float

    @property
    def period(self) -> float:
        """``1 / f`` [s]."""
        return 1.0 / self.frequency


class Climbing(Curve):
    """A trajectory that does not repeat, defined on ``[0, duration]``."""

    @property
    def period(self) -> None:
        """The path does not repeat (it climbs)."""
        return None
