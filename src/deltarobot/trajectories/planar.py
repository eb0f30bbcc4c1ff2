"""The thesis's periodic paths in a horizontal plane: circle, figure 8 and rose."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import ArrayLike

from .._validate import integer, positive
from ..units import INCH
from .base import PVA, THESIS_CENTER, FloatArray, Periodic, checked, stack, vector3


@dataclass(frozen=True)
class Circle(Periodic):
    """The thesis circle (§5.4, appendix C), in a horizontal plane.

    ``x = cx + R cos(2π f t)``, ``y = cy + R sin(2π f t)``, ``z = cz``.

    Parameters
    ----------
    radius : float
        ``R`` [m]; default 10 in = 0.254 m.
    center : (3,) float
        ``(cx, cy, cz)`` [m]; default (0, 0, -30 in) = (0, 0, -0.762) m.
    frequency : float
        Turns per second ``f`` [Hz]; default 0.5 Hz.

    Raises
    ------
    ValueError
        A parameter is not finite, ``radius`` or ``frequency`` is not > 0, or ``center``
        is not three numbers.
    """

    radius: float = checked(10.0 * INCH, positive)
    center: tuple[float, float, float] = checked(THESIS_CENTER, vector3)
    frequency: float = checked(0.5, positive)

    def _pva(self, tt: FloatArray) -> PVA:
        w = 2.0 * math.pi * self.frequency
        c, s = np.cos(w * tt), np.sin(w * tt)
        cx, cy, cz = self.center
        r = self.radius
        zero = np.zeros_like(tt)
        p = stack(cx + r * c, cy + r * s, cz + zero)
        v = stack(-r * w * s, r * w * c, zero)
        a = stack(-r * w * w * c, -r * w * w * s, zero)
        return p, v, a


@dataclass(frozen=True)
class Figure8(Periodic):
    """The thesis's "number 8" (Fig. 5.28 lines 2-3, Fig. 5.29), a lemniscate of Gerono.

    ``x = cx + (A/2) sin(2φ)``, ``y = cy + A sin(φ)``, ``z = cz``, ``φ = 2π f t``: the
    thesis's ``x = 1 + 10 cos t sin t``, ``y = 1 + 10 sin t`` [in] with ``A = 10 in``,
    run at the circle's 0.5 Hz. The thesis's 1 in offsets are left out of the default
    centre (pass ``center=(0.0254, 0.0254, -0.762)`` to keep them).

    Parameters
    ----------
    amplitude : float
        ``A``, half the height of the 8 along y [m]; its half-width along x is ``A/2``.
        Default 10 in = 0.254 m.
    center : (3,) float
        Crossing point of the 8 [m]; default (0, 0, -0.762).
    frequency : float
        Figure-eights per second [Hz]; default 0.5.

    Raises
    ------
    ValueError
        A parameter is not finite, ``amplitude`` or ``frequency`` is not > 0.
    """

    amplitude: float = checked(10.0 * INCH, positive)
    center: tuple[float, float, float] = checked(THESIS_CENTER, vector3)
    frequency: float = checked(0.5, positive)

    def _pva(self, tt: FloatArray) -> PVA:
        w = 2.0 * math.pi * self.frequency
        a_ = self.amplitude
        s1, c1 = np.sin(w * tt), np.cos(w * tt)
        s2, c2 = np.sin(2 * w * tt), np.cos(2 * w * tt)
        cx, cy, cz = self.center
        zero = np.zeros_like(tt)
        p = stack(cx + 0.5 * a_ * s2, cy + a_ * s1, cz + zero)
        v = stack(a_ * w * c2, a_ * w * c1, zero)
        a = stack(-2.0 * a_ * w * w * s2, -a_ * w * w * s1, zero)
        return p, v, a


@dataclass(frozen=True)
class Rose(Periodic):
    """The thesis's rose (Fig. 5.28 lines 6-8), smoothed where it meets the centre.

    The thesis writes ``r = 5 √|2 sin 5t|``, ``x = r cos t``, ``y = r sin t`` [in]: ten
    petals. ``√|u|`` has an infinite slope at ``u = 0``, so the platform would reach the
    centre with infinite speed. We use the smooth stand-in

        ``ρ(u) = u² (u² + δ²)^(-3/4) = √|u| · (1 + δ²/u²)^(-3/4)``,

    which equals ``√|u|`` far from ``u = 0`` and ``u²/δ^(3/2)`` near it, so the path still
    passes through the centre, at rest, with a finite acceleration there:

        ``r = A ρ(2 sin kφ)``, ``x = cx + r cos φ``, ``y = cy + r sin φ``, ``z = cz``,
        ``φ = 2π f t``.

    The petal tips are at ``A·4 (4 + δ²)^(-3/4)`` (``A√2`` for δ → 0; 5 % less for the
    default δ). The thesis's ``t`` is the angle ``φ`` (f = 1/2π Hz); the default ``f`` is
    slower, 2 s a petal, which keeps the peak acceleration near the centre, about
    ``8 A k² (2π f)² δ^(-3/2)``, to about 7 m/s².

    Parameters
    ----------
    amplitude : float
        ``A`` [m]; default 5 in = 0.127 m.
    petals_factor : int
        ``k``; the rose has ``2k`` petals. Default 5.
    center : (3,) float
        [m]; default (0, 0, -0.762).
    frequency : float
        Full roses per second ``f`` [Hz]; default 0.05 (20 s for the ten petals).
    delta : float
        Smoothing ``δ`` > 0 of ``√|u|`` (u ∈ [-2, 2]); default 0.5.

    Raises
    ------
    ValueError
        A parameter is not finite or not > 0, or ``petals_factor`` is not a positive
        whole number.
    """

    amplitude: float = checked(5.0 * INCH, positive)
    petals_factor: int = checked(5, partial(integer, low=1))
    center: tuple[float, float, float] = checked(THESIS_CENTER, vector3)
    frequency: float = checked(0.05, positive)
    delta: float = checked(0.5, positive)

    def radius(self, u: ArrayLike) -> PVA:
        """``A ρ(u)`` and its first two derivatives with respect to ``u`` [m]."""
        uu = np.asarray(u, dtype=float)
        d2 = self.delta**2
        w = uu * uu + d2
        rho = uu * uu * w**-0.75
        drho = uu * (0.5 * uu * uu + 2.0 * d2) * w**-1.75
        ddrho = (-0.25 * uu**4 - 3.5 * d2 * uu * uu + 2.0 * d2 * d2) * w**-2.75
        return self.amplitude * rho, self.amplitude * drho, self.amplitude * ddrho

    def _pva(self, tt: FloatArray) -> PVA:
        w = 2.0 * math.pi * self.frequency
        k = self.petals_factor
        phi = w * tt
        u = 2.0 * np.sin(k * phi)
        du = 2.0 * k * w * np.cos(k * phi)
        ddu = -2.0 * k * k * w * w * np.sin(k * phi)
        r0, r1, r2 = self.radius(u)
        r, dr, ddr = r0, r1 * du, r2 * du * du + r1 * ddu
        c, s = np.cos(phi), np.sin(phi)
        cx, cy, cz = self.center
        zero = np.zeros_like(tt)
        p = stack(cx + r * c, cy + r * s, cz + zero)
        v = stack(dr * c - r * w * s, dr * s + r * w * c, zero)
        a = stack(
            ddr * c - 2.0 * dr * w * s - r * w * w * c,
            ddr * s + 2.0 * dr * w * c - r * w * w * s,
            zero,
        )
        return p, v, a
