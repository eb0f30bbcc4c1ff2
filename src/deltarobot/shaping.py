"""Input shaping of the reference against a lightly damped mode: ZV and ZVD shapers.

A shaper is a train of impulses ``A_i δ(t − t_i)`` that sums to 1; the reference is
convolved with it, ``p_s(t) = Σ A_i p(t − t_i)``, so that the vibrations the impulses
excite in a mode of frequency ``f`` and damping ratio ``ζ`` cancel (Singer & Seering,
"Preshaping command inputs to reduce system vibration", J. Dyn. Sys. Meas. Control
112(1), 1990). With ``K = exp(−ζπ/√(1 − ζ²))`` and the damped half period
``T_d/2 = 1/(2 f √(1 − ζ²))``:

* ZV: ``A = (1, K)/(1 + K)`` at ``t = (0, T_d/2)``: zero residual vibration at ``f``;
* ZVD: ``A = (1, 2K, K²)/(1 + K)²`` at ``t = (0, T_d/2, T_d)``: zero residual vibration
  and zero slope of it at ``f``, so robust to an error in ``f``, at twice the delay.

:class:`Shaped` is a trajectory shaped this way (in Cartesian space, before inverse
kinematics: the platform's path itself is shaped); a scenario's ``[shaping]`` table
applies it (docs/controllers.md).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import positive, real
from .trajectories.base import PVA, Trajectory

FloatArray = NDArray[np.float64]


class ShaperKind(enum.Enum):
    """Which shaper (the value is its TOML spelling)."""

    ZV = "zv"
    ZVD = "zvd"


@dataclass(frozen=True)
class InputShaper:
    """A ZV or ZVD shaper for a mode of ``frequency`` [Hz] > 0 and ``damping`` ratio in
    [0, 1).

    Raises
    ------
    ValueError
        An unknown kind, or a frequency or damping outside its range.
    """

    kind: ShaperKind = ShaperKind.ZV
    frequency: float = 1.0
    damping: float = 0.0

    def __post_init__(self) -> None:
        try:
            kind = ShaperKind(self.kind)
        except ValueError:
            allowed = ", ".join(repr(k.value) for k in ShaperKind)
            raise ValueError(f"shaping.kind must be one of {allowed}, got {self.kind!r}") from None
        object.__setattr__(self, "kind", kind)
        object.__setattr__(
            self, "frequency", positive(self.frequency, "shaping.frequency", unit="Hz")
        )
        zeta = real(self.damping, "shaping.damping", low=0.0, high=1.0, high_open=True)
        object.__setattr__(self, "damping", zeta)

    def impulses(self) -> tuple[FloatArray, FloatArray]:
        """The amplitudes (n,) (summing to 1) and times (n,) [s] of the impulses."""
        zeta = self.damping
        root = math.sqrt(1.0 - zeta * zeta)
        k = math.exp(-zeta * math.pi / root)
        half = 0.5 / (self.frequency * root)
        if self.kind is ShaperKind.ZV:
            return np.array([1.0, k]) / (1.0 + k), np.array([0.0, half])
        return np.array([1.0, 2.0 * k, k * k]) / (1.0 + k) ** 2, np.array([0.0, half, 2 * half])

    @property
    def delay(self) -> float:
        """How long the shaped reference lags behind the shaper's start [s]: its last
        impulse's time."""
        return float(self.impulses()[1][-1])

    def residual_vibration(self, frequency: float, damping: float | None = None) -> float:
        """The shaper's residual vibration at a mode of ``frequency`` [Hz] (and
        ``damping``, default the design's), relative to an unshaped step: the amplitude
        ``|Σ A_i e^{ζω t_i} e^{jω_d t_i}|`` over its value for one unit impulse."""
        zeta = self.damping if damping is None else damping
        w = 2.0 * math.pi * frequency
        wd = w * math.sqrt(1.0 - zeta * zeta)
        amp, t = self.impulses()
        grow = np.exp(zeta * w * (t - t[-1]))
        return float(abs(np.sum(amp * grow * np.exp(1j * wd * t))))


@dataclass(frozen=True)
class Shaped:
    """``trajectory`` shaped by ``shaper``: ``Σ A_i x(t − t_i)`` of its position, velocity
    and acceleration, each impulse's term held at the trajectory's start before it
    begins (a start at rest, as the simulations start). Same period and duration."""

    trajectory: Trajectory
    shaper: InputShaper

    @property
    def period(self) -> float | None:
        """The trajectory's period [s] (a shaped periodic path repeats as it does)."""
        return self.trajectory.period

    @property
    def duration(self) -> float | None:
        """The trajectory's duration [s]."""
        return self.trajectory.duration

    def evaluate(self, t: ArrayLike) -> PVA:
        """Shaped position [m], velocity [m/s], acceleration [m/s²], each (N, 3)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        amp, delays = self.shaper.impulses()
        p0 = self.trajectory.evaluate(np.zeros(1))[0]
        out = [np.zeros((tt.size, 3)) for _ in range(3)]
        for a_i, t_i in zip(amp, delays, strict=True):
            shifted = tt - t_i
            before = shifted < 0.0
            p, v, acc = self.trajectory.evaluate(np.where(before, 0.0, shifted))
            p = np.where(before[:, None], p0, p)
            v = np.where(before[:, None], 0.0, v)
            acc = np.where(before[:, None], 0.0, acc)
            for total, x in zip(out, (p, v, acc), strict=True):
                total += a_i * x
        return out[0], out[1], out[2]
