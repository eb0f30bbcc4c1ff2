"""Disturbances and model mismatch, as pure data.

Each is a frozen dataclass that checks itself when built and has vectorised methods;
the simulator precomputes arrays from them on its own time grid. Units are SI:
torques [N m], masses [kg], angles [rad], times [s]. A method that takes times ``t``
raises ``ValueError`` when ``t`` is not a finite 1-D array (a scalar is one time).

- :class:`SinusoidalDisturbance`, :class:`ThesisDisturbance`: joint torques ``τ_d(t)``.
- :class:`PayloadSquareWave`: an extra platform mass picked and dropped periodically.
- :class:`ModelMismatch`: a robot whose masses and inertias differ from the nominal one.

The measurement chain (noise, encoder quantisation, delay) is
:class:`deltarobot.scenarios.Sensor` and the actuator limit ``Scenario.effective_torque_limit``;
both act inside the compiled loop (docs/simulator.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import checked
from .robot import DeltaRobot
from .units import NEWTON_INCH

FloatArray = NDArray[np.float64]


def _times(t: ArrayLike, owner: object) -> FloatArray:
    arr = np.asarray(t, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1 or not np.isfinite(arr).all():
        raise ValueError(
            f"{type(owner).__name__}: t must be a finite array of shape (N,) [s], "
            f"got shape {arr.shape}"
        )
    return arr


def _tuple2(value: ArrayLike) -> tuple[tuple[float, ...], ...]:
    arr = np.asarray(value, dtype=float)
    return tuple(tuple(float(x) for x in row) for row in arr)


# --------------------------------------------------------------------------- torques


@runtime_checkable
class TorqueDisturbance(Protocol):
    """An external joint torque as a function of time."""

    def torque(self, t: ArrayLike) -> FloatArray:
        """``τ_d`` [N m], shape (N, 3), at the times ``t`` (N,) [s]."""
        ...


@dataclass(frozen=True)
class SinusoidalDisturbance:
    """Joint torques that are sums of sines, ``τ_i(t) = Σ_j A_ij sin(2π f_j t + φ_ij)``.

    Parameters
    ----------
    amplitudes : array_like, shape (3, k)
        ``A_ij`` [N m] of joint ``i`` at frequency ``j``.
    frequencies : array_like, shape (k,)
        ``f_j`` [Hz], >= 0.
    phases : array_like, shape (k,) or (3, k), optional
        ``φ_ij`` [rad]; a (k,) row is shared by the three joints. Default zeros.
        A cosine term has phase π/2.

    Stored as nested tuples (hashable); :attr:`amplitude_array` and friends give arrays.

    Raises
    ------
    ValueError
        A shape is wrong, an entry is not finite, or a frequency is negative.
    """

    amplitudes: tuple[tuple[float, ...], ...]
    frequencies: tuple[float, ...]
    phases: tuple[tuple[float, ...], ...] | tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        try:
            amp = np.asarray(self.amplitudes, dtype=float)
            freq = np.asarray(self.frequencies, dtype=float)
            phase = np.zeros(freq.shape) if self.phases is None else np.asarray(self.phases, float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"SinusoidalDisturbance: entries must be numbers ({exc})") from None
        if freq.ndim != 1 or freq.size == 0:
            raise ValueError(
                f"SinusoidalDisturbance.frequencies must have shape (k,), k >= 1 [Hz], "
                f"got shape {freq.shape}"
            )
        k = freq.size
        if amp.shape != (3, k):
            raise ValueError(
                f"SinusoidalDisturbance.amplitudes must have shape (3, {k}) [N m] to match "
                f"{k} frequencies, got shape {amp.shape}"
            )
        if phase.shape not in ((k,), (3, k)):
            raise ValueError(
                f"SinusoidalDisturbance.phases must have shape ({k},) or (3, {k}) [rad], "
                f"got shape {phase.shape}"
            )
        for name, arr in (("amplitudes", amp), ("frequencies", freq), ("phases", phase)):
            if not np.isfinite(arr).all():
                raise ValueError(f"SinusoidalDisturbance.{name} must be finite, got {arr.tolist()}")
        if (freq < 0).any():
            raise ValueError(
                f"SinusoidalDisturbance.frequencies must be >= 0 Hz, got {freq.tolist()}"
            )
        object.__setattr__(self, "amplitudes", _tuple2(amp))
        object.__setattr__(self, "frequencies", tuple(float(f) for f in freq))
        object.__setattr__(self, "phases", _tuple2(np.broadcast_to(phase, (3, k))))

    @property
    def amplitude_array(self) -> FloatArray:
        """``A`` [N m], shape (3, k)."""
        return np.array(self.amplitudes)

    @property
    def frequency_array(self) -> FloatArray:
        """``f`` [Hz], shape (k,)."""
        return np.array(self.frequencies)

    @property
    def phase_array(self) -> FloatArray:
        """``φ`` [rad], shape (3, k)."""
        return np.array(self.phases)

    def torque(self, t: ArrayLike) -> FloatArray:
        """``τ_d`` [N m], shape (N, 3), at the times ``t`` (N,) [s]."""
        tt = _times(t, self)
        arg = 2.0 * math.pi * tt[:, None, None] * self.frequency_array + self.phase_array
        return np.einsum("nik,ik->ni", np.sin(arg), self.amplitude_array)

    def scaled(self, factor: float) -> SinusoidalDisturbance:
        """The same disturbance with every amplitude times ``factor``."""
        return SinusoidalDisturbance(
            _tuple2(self.amplitude_array * float(factor)), self.frequencies, self.phases
        )


#: §5.8's amplitudes [N in]: rows are joints, columns the 1.25 Hz sine and the 2.5 Hz cosine
THESIS_AMPLITUDES_NIN = ((26.0, 16.0), (21.0, 21.0), (19.0, 27.0))


@dataclass(frozen=True)
@checked("scale | >= 0 | –")
class ThesisDisturbance:
    """The time-varying disturbance of thesis §5.8, read in N·in and converted to N·m.

    ``τ_1 = 26 sin(2.5πt) + 16 cos(5πt)``, ``τ_2 = 21 sin(2.5πt) + 21 cos(5πt)``,
    ``τ_3 = 19 sin(2.5πt) + 27 cos(5πt)`` [N in] times ``scale``; 1 N in = 0.0254 N m,
    so 26 N in = 0.6604 N m. It is a :class:`SinusoidalDisturbance` (see
    :meth:`as_sinusoidal`) at 1.25 Hz and 2.5 Hz.

    Parameters
    ----------
    scale : float
        Factor on every amplitude, >= 0; default 1.

    Raises
    ------
    ValueError
        ``scale`` is negative or not finite.
    """

    scale: float = 1.0

    def as_sinusoidal(self) -> SinusoidalDisturbance:
        """This disturbance as a :class:`SinusoidalDisturbance` [N m]."""
        amp = np.array(THESIS_AMPLITUDES_NIN) * NEWTON_INCH * self.scale
        return SinusoidalDisturbance(_tuple2(amp), (1.25, 2.5), (0.0, 0.5 * math.pi))

    def torque(self, t: ArrayLike) -> FloatArray:
        """``τ_d`` [N m], shape (N, 3), at the times ``t`` (N,) [s]."""
        return self.as_sinusoidal().torque(t)


# --------------------------------------------------------------------------- payload, model


@dataclass(frozen=True)
@checked(
    """
    mass   | >= 0      | kg
    period | > 0       | s
    duty   | in [0, 1] | –
    phase  | real      | –
    """,
)
class PayloadSquareWave:
    """An extra platform mass that is picked up and dropped periodically.

    The payload is on while ``frac(t / period + phase) < duty`` (the rule the compiled
    simulation loop applies); :meth:`mass_at` gives it on a time grid, the field
    ``mass`` is its size.

    Parameters
    ----------
    mass : float
        Payload [kg], >= 0.
    period : float
        Pick-and-drop period [s], > 0.
    duty : float
        Share of the period with the payload on, in [0, 1]; default 0.5.
    phase : float
        Advance of the cycle as a fraction of the period [-] (any finite value, taken
        mod 1): the cycle that starts with a pick-up begins at
        ``(1 - frac(phase)) · period`` (at t = 0 if ``frac(phase) == 0``), and the
        payload is already on at t = 0 if ``frac(phase) < duty``. Default 0.

    Raises
    ------
    ValueError
        A parameter is outside its range or not finite.
    """

    mass: float
    period: float
    duty: float = 0.5
    phase: float = 0.0

    def mass_at(self, t: ArrayLike) -> FloatArray:
        """Payload mass [kg], shape (N,), at the times ``t`` (N,) [s]."""
        tt = _times(t, self)
        on = np.mod(tt / self.period + self.phase, 1.0) < self.duty
        return np.where(on, self.mass, 0.0)


@dataclass(frozen=True)
@checked(
    """
    mass_scale    | >= 0 | –
    inertia_scale | >= 0 | –
    damping_scale | >= 0 | –
    payload       | >= 0 | kg
    """,
)
class ModelMismatch:
    """Scale factors between a nominal robot and the true one.

    Parameters
    ----------
    mass_scale : float
        Factor on ``m_arm``, ``m_rod``, ``m_platform`` and ``m_elbow``, >= 0; default 1.
    inertia_scale : float
        Factor on ``motor_inertia``, >= 0; default 1.
    damping_scale : float
        Factor on ``damping``, >= 0; default 1.
    payload : float
        Mass added to the platform after scaling [kg], >= 0; default 0.

    Raises
    ------
    ValueError
        A factor is negative or not finite.
    """

    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    damping_scale: float = 1.0
    payload: float = 0.0

    def apply(self, robot: DeltaRobot) -> DeltaRobot:
        """A copy of ``robot`` with the factors applied (``robot.replace``).

        Raises
        ------
        ValueError
            The scaled robot is invalid (for example every inertia is zero).
        """
        s = self.mass_scale
        return robot.replace(
            m_arm=robot.m_arm * s,
            m_rod=robot.m_rod * s,
            m_platform=robot.m_platform * s + self.payload,
            m_elbow=robot.m_elbow * s,
            motor_inertia=robot.motor_inertia * self.inertia_scale,
            damping=robot.damping * self.damping_scale,
        )
