"""The built-in trajectories by name: :data:`NAMES`, :func:`get` and :func:`name_of`."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from .base import Trajectory
from .pick_and_place import MotionLaw, PickAndPlace
from .planar import Circle, Figure8, Rose
from .spatial import Helix, Spiral3D

_CLASSES: dict[str, Callable[..., Trajectory]] = {
    "circle": Circle,
    "figure8": Figure8,
    "rose": Rose,
    "spiral": Spiral3D,
    "helix": Helix,
    "pick-and-place": PickAndPlace,
}
#: names accepted by :func:`get`
NAMES: tuple[str, ...] = tuple(_CLASSES)


def get(name: str, **params: Any) -> Trajectory:
    """The trajectory called ``name`` with parameters ``params`` (the class's fields).

    A ``law`` given as a string (``"quintic"``, ``"cycloidal"``, ``"trapezoidal"``) is
    parsed into a :class:`MotionLaw`.

    Raises
    ------
    ValueError
        ``name`` is not one of :data:`NAMES`, a parameter is not a field of that
        trajectory, or a value is not allowed.
    """
    try:
        cls = _CLASSES[name]
    except KeyError:
        raise ValueError(f"unknown trajectory {name!r}; choose one of {', '.join(NAMES)}") from None
    fields = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
    unknown = sorted(set(params) - set(fields))
    if unknown:
        raise ValueError(
            f"trajectory {name!r} has no parameter {', '.join(map(repr, unknown))}; "
            f"allowed: {', '.join(fields)}"
        )
    if "law" in params and isinstance(params["law"], str):
        try:
            params["law"] = MotionLaw(params["law"].lower())
        except ValueError:
            allowed = ", ".join(m.value for m in MotionLaw)
            raise ValueError(
                f"trajectory {name!r}: law must be one of {allowed}, got {params['law']!r}"
            ) from None
    return cls(**params)


def name_of(trajectory: Trajectory) -> str:
    """The :data:`NAMES` entry of a built-in trajectory (what :func:`get` takes).

    Raises
    ------
    ValueError
        ``trajectory`` is not an instance of a built-in trajectory class.
    """
    for name, cls in _CLASSES.items():
        if type(trajectory) is cls:
            return name
    raise ValueError(
        f"{type(trajectory).__name__} is not a built-in trajectory; only those can be saved"
    )
