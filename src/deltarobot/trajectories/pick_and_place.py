"""The Adept pick-and-place cycle and the rest-to-rest motion laws of its segments."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validate import positive, real
from .base import PVA, THESIS_CENTER, Curve, FloatArray, checked, vector3


class MotionLaw(Enum):
    """Rest-to-rest motion laws ``s(τ)`` on ``τ ∈ [0, 1]``, ``s(0) = 0``, ``s(1) = 1``."""

    #: constant acceleration, (cruise), constant deceleration; with the ramp fraction 1/2
    #: it is the thesis's "constant acceleration motion law" (triangular speed profile)
    TRAPEZOIDAL = "trapezoidal"
    #: ``τ - sin(2πτ)/2π``: zero speed and acceleration at both ends
    CYCLOIDAL = "cycloidal"
    #: ``10τ³ - 15τ⁴ + 6τ⁵``: zero speed and acceleration at both ends
    QUINTIC = "quintic"

    def profile(self, tau: ArrayLike, ramp_fraction: float = 0.5) -> PVA:
        """``s(τ)``, ``s'(τ)``, ``s''(τ)`` for ``τ`` in [0, 1] (clipped), each like ``tau``.

        Parameters
        ----------
        tau : array_like
            Normalised time [-].
        ramp_fraction : float
            For TRAPEZOIDAL only: the share of the segment spent accelerating (and as
            much decelerating), in (0, 0.5]; ignored by the other laws.

        Raises
        ------
        ValueError
            ``ramp_fraction`` is outside (0, 0.5].
        """
        x = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
        if self is MotionLaw.CYCLOIDAL:
            two_pi = 2.0 * math.pi
            return (
                x - np.sin(two_pi * x) / two_pi,
                1.0 - np.cos(two_pi * x),
                two_pi * np.sin(two_pi * x),
            )
        if self is MotionLaw.QUINTIC:
            x2 = x * x
            return (
                x2 * x * (10.0 - 15.0 * x + 6.0 * x2),
                30.0 * x2 * (1.0 - 2.0 * x + x2),
                60.0 * x * (1.0 - 3.0 * x + 2.0 * x2),
            )
        r = _ramp_fraction(ramp_fraction, "ramp_fraction")
        vmax = 1.0 / (1.0 - r)
        acc = vmax / r
        rising, falling = x < r, x >= 1.0 - r  # right-continuous s''
        y = 1.0 - x
        s = np.where(rising, 0.5 * acc * x * x, 0.5 * acc * r * r + vmax * (x - r))
        s = np.where(falling, 1.0 - 0.5 * acc * y * y, s)
        ds = np.where(rising, acc * x, np.where(falling, acc * y, vmax))
        dds = np.where(rising, acc, np.where(falling, -acc, 0.0))
        return s, ds, dds


def _ramp_fraction(value: Any, name: str) -> float:
    """The accelerating share of a trapezoidal segment, in (0, 0.5]."""
    return real(value, name, low=0.0, high=0.5, low_open=True)


def _law(value: Any, name: str) -> MotionLaw:
    if not isinstance(value, MotionLaw):
        allowed = ", ".join(f"MotionLaw.{m.name}" for m in MotionLaw)
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    return value


@dataclass(frozen=True)
class PickAndPlace(Curve):
    """The Adept cycle: up 25 mm, across 305 mm, down 25 mm, and back, repeated.

    Six straight segments between the waypoints ``P0 → P0+h ẑ → P1+h ẑ → P1`` and back
    the same way, where ``P0 = center - (w/2) d̂`` and ``P1 = center + (w/2) d̂`` are the
    pick and place points and ``d̂ = (cos heading, sin heading, 0)``. Each segment starts
    and ends at rest and follows ``P_start + s(τ) (P_end - P_start)`` with the motion law
    ``s``. Segment times are proportional to the square roots of their lengths, so every
    segment has the same peak acceleration (that of a rest-to-rest law scales as
    ``L / T²``); the six add up to ``cycle_time``.

    Parameters
    ----------
    cycle_time : float
        Time of one full cycle [s]; default 2.0.
    law : MotionLaw
        Motion law of every segment; default QUINTIC.
    height : float
        Lift ``h`` [m]; default 0.025.
    width : float
        Distance ``w`` between pick and place [m]; default 0.305.
    center : (3,) float
        Midpoint between pick and place, at their height [m]; default (0, 0, -0.762).
    heading : float
        Direction of travel from pick to place, about z from +x [rad]; default 0.
    ramp_fraction : float
        Accelerating share of each segment for ``MotionLaw.TRAPEZOIDAL`` in (0, 0.5];
        default 0.5 (pure constant acceleration); 1/3 gives the classic trapezoid.

    Raises
    ------
    ValueError
        A parameter is not finite, a length or ``cycle_time`` is not > 0, ``law`` is not
        a MotionLaw, or ``ramp_fraction`` is outside (0, 0.5].
    """

    cycle_time: float = checked(2.0, positive)
    law: MotionLaw = checked(MotionLaw.QUINTIC, _law)  # noqa: RUF009 (a dataclasses.field)
    height: float = checked(0.025, positive)
    width: float = checked(0.305, positive)
    center: tuple[float, float, float] = checked(THESIS_CENTER, vector3)
    heading: float = checked(0.0, real)
    ramp_fraction: float = checked(0.5, _ramp_fraction)

    @property
    def period(self) -> float:
        """``cycle_time`` [s]."""
        return self.cycle_time

    def waypoints(self) -> FloatArray:
        """The seven corners of one cycle, first = last = pick point [m], shape (7, 3)."""
        c = np.asarray(self.center)
        d = np.array([math.cos(self.heading), math.sin(self.heading), 0.0])
        up = np.array([0.0, 0.0, self.height])
        pick, place = c - 0.5 * self.width * d, c + 0.5 * self.width * d
        return np.array([pick, pick + up, place + up, place, place + up, pick + up, pick])

    def segment_times(self) -> FloatArray:
        """Start times of the six segments and the cycle end [s], shape (7,)."""
        lengths = np.linalg.norm(np.diff(self.waypoints(), axis=0), axis=1)
        share = np.sqrt(lengths) / np.sqrt(lengths).sum()
        return np.concatenate([[0.0], np.cumsum(share) * self.cycle_time])

    def _pva(self, tt: FloatArray) -> PVA:
        pts = self.waypoints()
        breaks = self.segment_times()
        local = np.mod(tt, self.cycle_time)
        seg = np.clip(np.searchsorted(breaks, local, side="right") - 1, 0, 5)
        span = (breaks[1:] - breaks[:-1])[seg]
        s, ds, dds = self.law.profile((local - breaks[seg]) / span, self.ramp_fraction)
        delta = (pts[1:] - pts[:-1])[seg]
        p = pts[seg] + s[:, None] * delta
        v = (ds / span)[:, None] * delta
        a = (dds / span**2)[:, None] * delta
        return p, v, a
