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

Frames: base plane z = 0 with the platform below (z < 0); "up" is +z.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
PVA = tuple[FloatArray, FloatArray, FloatArray]

INCH = 0.0254  # m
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


# --------------------------------------------------------------------------- validation


def _number(obj: object, field: str, *, positive: bool = False, nonzero: bool = False) -> float:
    """Check that ``obj.field`` is a finite float (> 0, or != 0, if asked) and store it."""
    value = getattr(obj, field)
    allowed = "> 0" if positive else "!= 0" if nonzero else ""
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = math.nan
    ok = not isinstance(value, bool) and math.isfinite(x)
    ok = ok and not (positive and x <= 0) and not (nonzero and x == 0)
    if not ok:
        raise ValueError(
            f"{type(obj).__name__}.{field} must be a finite number {allowed}".rstrip()
            + f", got {value!r}"
        )
    object.__setattr__(obj, field, x)
    return x


def _vector3(obj: object, field: str) -> tuple[float, float, float]:
    value = getattr(obj, field)
    name = f"{type(obj).__name__}.{field}"
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 3 finite coordinates [m], got {value!r}") from None
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise ValueError(f"{name} must be 3 finite coordinates [m], got {value!r}")
    vec = (float(arr[0]), float(arr[1]), float(arr[2]))
    object.__setattr__(obj, field, vec)
    return vec


def _times(t: ArrayLike, owner: object, duration: float | None = None) -> FloatArray:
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


def _stack(x: FloatArray, y: FloatArray, z: FloatArray) -> FloatArray:
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


# --------------------------------------------------------------------------- planar curves


class _Periodic:
    """A trajectory that repeats at ``frequency`` [Hz] and is defined for every ``t``."""

    frequency: float

    @property
    def period(self) -> float:
        """``1 / f`` [s]."""
        return 1.0 / self.frequency

    @property
    def duration(self) -> None:
        """Defined for every ``t``."""
        return None


@dataclass(frozen=True)
class Circle(_Periodic):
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

    radius: float = 10.0 * INCH
    center: tuple[float, float, float] = THESIS_CENTER
    frequency: float = 0.5

    def __post_init__(self) -> None:
        _number(self, "radius", positive=True)
        _vector3(self, "center")
        _number(self, "frequency", positive=True)

    def evaluate(self, t: ArrayLike) -> PVA:
        """Position [m], velocity [m/s] and acceleration [m/s²], each (N, 3), at ``t`` (N,) [s].

        Raises
        ------
        ValueError
            ``t`` is not a finite 1-D array.
        """
        tt = _times(t, self)
        w = 2.0 * math.pi * self.frequency
        c, s = np.cos(w * tt), np.sin(w * tt)
        cx, cy, cz = self.center
        r = self.radius
        zero = np.zeros_like(tt)
        p = _stack(cx + r * c, cy + r * s, cz + zero)
        v = _stack(-r * w * s, r * w * c, zero)
        a = _stack(-r * w * w * c, -r * w * w * s, zero)
        return p, v, a


@dataclass(frozen=True)
class Figure8(_Periodic):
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

    amplitude: float = 10.0 * INCH
    center: tuple[float, float, float] = THESIS_CENTER
    frequency: float = 0.5

    def __post_init__(self) -> None:
        _number(self, "amplitude", positive=True)
        _vector3(self, "center")
        _number(self, "frequency", positive=True)

    def evaluate(self, t: ArrayLike) -> PVA:
        """Position [m], velocity [m/s] and acceleration [m/s²], each (N, 3), at ``t`` (N,) [s].

        Raises
        ------
        ValueError
            ``t`` is not a finite 1-D array.
        """
        tt = _times(t, self)
        w = 2.0 * math.pi * self.frequency
        a_ = self.amplitude
        s1, c1 = np.sin(w * tt), np.cos(w * tt)
        s2, c2 = np.sin(2 * w * tt), np.cos(2 * w * tt)
        cx, cy, cz = self.center
        zero = np.zeros_like(tt)
        p = _stack(cx + 0.5 * a_ * s2, cy + a_ * s1, cz + zero)
        v = _stack(a_ * w * c2, a_ * w * c1, zero)
        a = _stack(-2.0 * a_ * w * w * s2, -a_ * w * w * s1, zero)
        return p, v, a


@dataclass(frozen=True)
class Rose(_Periodic):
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

    amplitude: float = 5.0 * INCH
    petals_factor: int = 5
    center: tuple[float, float, float] = THESIS_CENTER
    frequency: float = 0.05
    delta: float = 0.5

    def __post_init__(self) -> None:
        _number(self, "amplitude", positive=True)
        k = self.petals_factor
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
            raise ValueError(f"Rose.petals_factor must be a whole number >= 1, got {k!r}")
        object.__setattr__(self, "petals_factor", int(k))
        _vector3(self, "center")
        _number(self, "frequency", positive=True)
        _number(self, "delta", positive=True)

    def radius(self, u: ArrayLike) -> PVA:
        """``A ρ(u)`` and its first two derivatives with respect to ``u`` [m]."""
        uu = np.asarray(u, dtype=float)
        d2 = self.delta**2
        w = uu * uu + d2
        rho = uu * uu * w**-0.75
        drho = uu * (0.5 * uu * uu + 2.0 * d2) * w**-1.75
        ddrho = (-0.25 * uu**4 - 3.5 * d2 * uu * uu + 2.0 * d2 * d2) * w**-2.75
        return self.amplitude * rho, self.amplitude * drho, self.amplitude * ddrho

    def evaluate(self, t: ArrayLike) -> PVA:
        """Position [m], velocity [m/s] and acceleration [m/s²], each (N, 3), at ``t`` (N,) [s].

        Raises
        ------
        ValueError
            ``t`` is not a finite 1-D array.
        """
        tt = _times(t, self)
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
        p = _stack(cx + r * c, cy + r * s, cz + zero)
        v = _stack(dr * c - r * w * s, dr * s + r * w * c, zero)
        a = _stack(
            ddr * c - 2.0 * dr * w * s - r * w * w * c,
            ddr * s + 2.0 * dr * w * c - r * w * w * s,
            zero,
        )
        return p, v, a


# --------------------------------------------------------------------------- 3-D curves


@dataclass(frozen=True)
class Spiral3D:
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

    amplitude: float = 10.0 * INCH
    center: tuple[float, float, float] = (0.0, 0.0, -0.70)
    rate: float = 0.5
    climb: float = 2.5 * INCH
    duration: float = 4.0 * math.pi

    def __post_init__(self) -> None:
        _number(self, "amplitude", positive=True)
        _vector3(self, "center")
        _number(self, "rate", positive=True)
        _number(self, "climb")
        _number(self, "duration", positive=True)

    @property
    def period(self) -> None:
        """The path does not repeat (it climbs)."""
        return None

    def evaluate(self, t: ArrayLike) -> PVA:
        """Position [m], velocity [m/s] and acceleration [m/s²], each (N, 3), at ``t`` (N,) [s].

        Raises
        ------
        ValueError
            ``t`` is not a finite 1-D array or lies outside ``[0, duration]``.
        """
        tt = _times(t, self, self.duration)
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
        p = _stack(
            cx + a_ * g * hx, cy + a_ * g * hy, cz + self.climb * (phi - 0.5 * w * self.duration)
        )
        v = _stack(
            a_ * (dg * hx + g * dhx),
            a_ * (dg * hy + g * dhy),
            np.full_like(tt, self.climb * w),
        )
        a = _stack(
            a_ * (ddg * hx + 2 * dg * dhx + g * ddhx),
            a_ * (ddg * hy + 2 * dg * dhy + g * ddhy),
            np.zeros_like(tt),
        )
        return p, v, a


@dataclass(frozen=True)
class Helix:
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

    radius: float = 0.15
    pitch: float = 0.05
    frequency: float = 0.5
    center: tuple[float, float, float] = THESIS_CENTER
    height: float = 0.2

    def __post_init__(self) -> None:
        _number(self, "radius", positive=True)
        _number(self, "pitch", nonzero=True)
        _number(self, "frequency", positive=True)
        _vector3(self, "center")
        _number(self, "height", positive=True)

    @property
    def period(self) -> None:
        """The path does not repeat (it climbs)."""
        return None

    @property
    def duration(self) -> float:
        """``height / (|pitch| f)`` [s]."""
        return self.height / (abs(self.pitch) * self.frequency)

    def evaluate(self, t: ArrayLike) -> PVA:
        """Position [m], velocity [m/s] and acceleration [m/s²], each (N, 3), at ``t`` (N,) [s].

        Raises
        ------
        ValueError
            ``t`` is not a finite 1-D array or lies outside ``[0, duration]``.
        """
        tt = _times(t, self, self.duration)
        w = 2.0 * math.pi * self.frequency
        c, s = np.cos(w * tt), np.sin(w * tt)
        cx, cy, cz = self.center
        r = self.radius
        vz = self.pitch * self.frequency
        z0 = cz - math.copysign(0.5 * self.height, self.pitch)
        p = _stack(cx + r * c, cy + r * s, z0 + vz * tt)
        v = _stack(-r * w * s, r * w * c, np.full_like(tt, vz))
        a = _stack(-r * w * w * c, -r * w * w * s, np.zeros_like(tt))
        return p, v, a


# --------------------------------------------------------------------------- pick and place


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
        r = float(ramp_fraction)
        if not (0.0 < r <= 0.5):
            raise ValueError(f"ramp_fraction must be in (0, 0.5], got {ramp_fraction!r}")
        vmax = 1.0 / (1.0 - r)
        acc = vmax / r
        rising, falling = x < r, x >= 1.0 - r  # right-continuous s''
        y = 1.0 - x
        s = np.where(rising, 0.5 * acc * x * x, 0.5 * acc * r * r + vmax * (x - r))
        s = np.where(falling, 1.0 - 0.5 * acc * y * y, s)
        ds = np.where(rising, acc * x, np.where(falling, acc * y, vmax))
        dds = np.where(rising, acc, np.where(falling, -acc, 0.0))
        return s, ds, dds


@dataclass(frozen=True)
class PickAndPlace:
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

    cycle_time: float = 2.0
    law: MotionLaw = MotionLaw.QUINTIC
    height: float = 0.025
    width: float = 0.305
    center: tuple[float, float, float] = THESIS_CENTER
    heading: float = 0.0
    ramp_fraction: float = 0.5

    def __post_init__(self) -> None:
        _number(self, "cycle_time", positive=True)
        if not isinstance(self.law, MotionLaw):
            allowed = ", ".join(f"MotionLaw.{m.name}" for m in MotionLaw)
            raise ValueError(f"PickAndPlace.law must be one of {allowed}, got {self.law!r}")
        _number(self, "height", positive=True)
        _number(self, "width", positive=True)
        _vector3(self, "center")
        _number(self, "heading")
        r = _number(self, "ramp_fraction", positive=True)
        if r > 0.5:
            raise ValueError(f"PickAndPlace.ramp_fraction must be in (0, 0.5], got {r!r}")

    @property
    def period(self) -> float:
        """``cycle_time`` [s]."""
        return self.cycle_time

    @property
    def duration(self) -> None:
        """Defined for every ``t`` (the cycle repeats)."""
        return None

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

    def evaluate(self, t: ArrayLike) -> PVA:
        """Position [m], velocity [m/s] and acceleration [m/s²], each (N, 3), at ``t`` (N,) [s].

        Raises
        ------
        ValueError
            ``t`` is not a finite 1-D array.
        """
        tt = _times(t, self)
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


# --------------------------------------------------------------------------- factory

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
