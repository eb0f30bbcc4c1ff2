"""Paths that climb through a bounded height: the thesis's 3-D spiral and a helix."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import positive, real
from ..units import INCH
from .base import PVA, THESIS_CENTER, Climbing, FloatArray, checked, nonzero, stack, vector3


@dataclass(frozen=True)
class Spiral3D(Climbing):
    """The thesis's 3-D spiral (Fig. 5.28 lines 9-11, Fig. 5.30), bounded in time.

    The thesis writes ``x = 10 sin 3t cos 10t``, ``y = 10 sin 3t sin 10t``,
    ``z = 2 + 2.5 t`` [in]. Taken literally ``z`` starts 2 in *above* the base and grows
    without bound. Our SI reading keeps the shape and makes it reachable: the thesis's
    ``t`` becomes the phase ``φ = ω t``, the climb of 2.5 in per unit of ``t`` becomes
    ``climb`` metres per radian of ``φ``, and the climb is centred on ``center``:

        ``x = cx + A sin 3φ cos 10φ``, ``y = cy + A sin 3φ sin 10φ``,
        ``z = cz + climb (φ - ω T / 2)``, for ``0 <= t <= T`` (``T = duration``).

    So it starts ``climb·ωT/2`` below the centre and ends as far above it. With the
    defaults it runs from z = -0.90 m (0.14 m below the thesis circle) up to -0.50 m;
    the default centre, 6 cm above the circle's, keeps the thesis robot's joints inside
    their ±π/2 limits (centred on the circle the lowest turn would need 1.58 rad).

    Parameters
    ----------
    amplitude : float
        ``A`` [m]; default 10 in = 0.254 m.
    center : (3,) float
        Middle of the path [m]; default (0, 0, -0.70).
    rate : float
        ``ω`` [rad/s]; default 0.5 (the thesis's ``t`` runs at 1 rad/s, which needs
        accelerations up to 28 m/s²; 0.5 rad/s needs 7).
    climb : float
        Rise per radian of phase [m/rad], either sign; default 2.5 in = 0.0635 m/rad.
    duration : float
        ``T`` [s]; default 4π s (one full pattern, φ from 0 to 2π, a rise of 0.40 m).

    Raises
    ------
    ValueError
        A parameter is not finite, or ``amplitude``, ``rate``, ``duration`` not > 0.
    """

    amplitude: float = checked(10.0 * INCH, positive)
    center: tuple[float, float, float] = checked((0.0, 0.0, -0.70), vector3)
    rate: float = checked(0.5, positive)
    climb: float = checked(2.5 * INCH, real)
    duration: float = checked(4.0 * math.pi, positive)

    def _pva(self, tt: FloatArray) -> PVA:
        w = self.rate
        phi = w * tt
        a_ = self.amplitude
        s3, c3 = np.sin(3 * phi), np.cos(3 * phi)
        s10, c10 = np.sin(10 * phi), np.cos(10 * phi)
        # g = sin 3φ and h = (cos 10φ, sin 10φ): x, y = A g h; derivatives by the product rule
        g, dg, ddg = s3, 3 * w * c3, -9 * w * w * s3
        cx, cy, cz = self.center
        hx, dhx, ddhx = c10, -10 * w * s10, -100 * w * w * c10
        hy, dhy, ddhy = s10, 10 * w * c10, -100 * w * w * s10
        p = stack(
            cx + a_ * g * hx, cy + a_ * g * hy, cz + self.climb * (phi - 0.5 * w * self.duration)
        )
        v = stack(
            a_ * (dg * hx + g * dhx),
            a_ * (dg * hy + g * dhy),
            np.full_like(tt, self.climb * w),
        )
        a = stack(
            a_ * (ddg * hx + 2 * dg * dhx + g * ddhx),
            a_ * (ddg * hy + 2 * dg * dhy + g * ddhy),
            np.zeros_like(tt),
        )
        return p, v, a


@dataclass(frozen=True)
class Helix(Climbing):
    """A circular helix about a vertical axis, climbing through a bounded height.

    ``x = cx + R cos φ``, ``y = cy + R sin φ``, ``z = z0 + pitch φ / 2π``, ``φ = 2π f t``,
    for ``0 <= t <= height / (|pitch| f)``, with ``z0 = cz - height/2`` for a positive
    pitch (it climbs) and ``cz + height/2`` for a negative one (it descends).

    Parameters
    ----------
    radius : float
        ``R`` [m]; default 0.15.
    pitch : float
        Rise per turn [m], not zero; default 0.05.
    frequency : float
        Turns per second ``f`` [Hz]; default 0.5.
    center : (3,) float
        Middle of the axis segment [m]; default (0, 0, -0.762).
    height : float
        Vertical extent of the path [m]; default 0.2 (four turns, 8 s).

    Raises
    ------
    ValueError
        A parameter is not finite, ``pitch`` is zero, or ``radius``, ``frequency`` or
        ``height`` is not > 0.
    """

    radius: float = checked(0.15, positive)
    pitch: float = checked(0.05, nonzero)
    frequency: float = checked(0.5, positive)
    center: tuple[float, float, float] = checked(THESIS_CENTER, vector3)
    height: float = checked(0.2, positive)

    @property
    def duration(self) -> float:
        """``height / (|pitch| f)`` [s]."""
        return self.height / (abs(self.pitch) * self.frequency)

    def _pva(self, tt: FloatArray) -> PVA:
        w = 2.0 * math.pi * self.frequency
        c, s = np.cos(w * tt), np.sin(w * tt)
        cx, cy, cz = self.center
        r = self.radius
        vz = self.pitch * self.frequency
        z0 = cz - math.copysign(0.5 * self.height, self.pitch)
        p = stack(cx + r * c, cy + r * s, z0 + vz * tt)
        v = stack(-r * w * s, r * w * c, np.full_like(tt, vz))
        a = stack(-r * w * w * c, -r * w * w * s, np.zeros_like(tt))
        return p, v, a
