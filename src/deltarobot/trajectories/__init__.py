"""Cartesian trajectories of the platform centre, with analytic derivatives.

Every trajectory is a frozen dataclass that checks its parameters when it is built and
has ``evaluate(t) -> (p, v, a)``: for times ``t`` of shape (N,) [s] it returns the
position [m], velocity [m/s] and acceleration [m/s²] of the platform centre, each of
shape (N, 3), from closed-form derivatives (no finite differences). ``period`` is the
time after which the path repeats (``None`` if it does not) and ``duration`` the length
of the time interval ``[0, duration]`` on which a bounded trajectory is defined
(``None``: every real ``t``).

The shapes are those of the thesis (§5.4, §5.9, Fig. 5.28, appendix C), converted from
inches to metres; see ``docs/trajectories.md`` for each reading. :func:`get` builds one
by name (:data:`NAMES`).

Modules: :mod:`.base` (the protocol, the checks, the base classes), :mod:`.planar`
(circle, figure 8, rose), :mod:`.spatial` (spiral, helix), :mod:`.pick_and_place`
(the Adept cycle and its motion laws), :mod:`.registry` (the names).

Frames: base plane z = 0 with the platform below (z < 0); "up" is +z.
"""

from ..units import INCH
from .base import PVA, THESIS_CENTER, FloatArray, Trajectory
from .pick_and_place import MotionLaw, PickAndPlace
from .planar import Circle, Figure8, Rose
from .registry import NAMES, get, name_of
from .spatial import Helix, Spiral3D

__all__ = [
    "INCH",
    "NAMES",
    "PVA",
    "THESIS_CENTER",
    "Circle",
    "Figure8",
    "FloatArray",
    "Helix",
    "MotionLaw",
    "PickAndPlace",
    "Rose",
    "Spiral3D",
    "Trajectory",
    "get",
    "name_of",
]
