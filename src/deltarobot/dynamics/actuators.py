"""DC motors with a gearbox at the actuated joints (thesis §3.6.3, eq. 3.74-3.76).

Per joint, with the motor angle ``θ_m = K_r θ`` (eq. 3.75):

    L di/dt = V - R i - K_b K_r θ̇          (eq. 3.74, back-EMF E_m = K_b θ̇_m)
    τ_joint = K_r K_m i                     (τ_m = K_m i and τ_m = τ_l / K_r, eq. 3.76)

The rotor's own inertia appears at the joint multiplied by ``K_r²``
(:attr:`DCMotor.reflected_inertia`); it belongs in ``DeltaRobot.motor_inertia``, i.e.
in ``M``, so the joint torque above is the torque the gearbox applies to the arm.

Two drive modes (:class:`DriveMode`): ``TORQUE`` (default) is an ideal current loop,
the command is the joint torque and the motor adds no state; ``VOLTAGE`` commands the
armature voltage and the three currents are states integrated with the robot's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._jit import njit
from .._layout import Layout
from .._validate import nonnegative, positive
from ..robot import DeltaRobot
from ..units import RPM

FloatArray = NDArray[np.float64]

#: the motor parameter vector (``DCMotor.params()``); table in docs/dynamics.md
MOTOR = Layout(
    "motor parameters",
    """
    resistance      | Ω       | R, armature resistance
    inductance      | H       | L, armature inductance
    torque_constant | N m/A   | K_m, motor side
    back_emf        | V s/rad | K_b, motor side
    gear_ratio      | –       | K_r = θ_m / θ
    mode            | –       | `DriveMode` code: 0 torque, 1 voltage
    """,
)
M_RESISTANCE, M_INDUCTANCE, M_TORQUE_CONSTANT = MOTOR.indices(
    "resistance", "inductance", "torque_constant"
)
M_BACK_EMF, M_GEAR_RATIO, M_MODE = MOTOR.indices("back_emf", "gear_ratio", "mode")
N_MOTOR_PARAMS = MOTOR.size


class DriveMode(IntEnum):
    """What the drive commands: the joint torque (ideal current loop) or the voltage."""

    TORQUE = 0
    VOLTAGE = 1


_TORQUE_MODE = float(DriveMode.TORQUE)  # as stored in the parameter vector


@njit
def motor_current_rate(mparams, voltage, current, dtheta, out):
    """``di/dt = (V - R i - K_b K_r θ̇) / L`` [A/s] of the three motors into ``out`` (3,).

    voltage [V], current [A], dtheta (joint side) [rad/s], each (3,). In torque mode the
    current follows the command instantly and ``out`` is zero.
    """
    if mparams[M_MODE] == _TORQUE_MODE:
        for i in range(3):
            out[i] = 0.0
        return
    r = mparams[M_RESISTANCE]
    emf = mparams[M_BACK_EMF] * mparams[M_GEAR_RATIO]
    inv_l = 1.0 / mparams[M_INDUCTANCE]
    for i in range(3):
        out[i] = (voltage[i] - r * current[i] - emf * dtheta[i]) * inv_l


@njit
def motor_joint_torque(mparams, command, current, out):
    """Joint torque [N m] into ``out`` (3,): ``command`` itself in torque mode (the
    commanded joint torque), ``K_r K_m i`` from ``current`` [A] in voltage mode."""
    if mparams[M_MODE] == _TORQUE_MODE:
        for i in range(3):
            out[i] = command[i]
        return
    gain = mparams[M_GEAR_RATIO] * mparams[M_TORQUE_CONSTANT]
    for i in range(3):
        out[i] = gain * current[i]


@njit
def _current_rate_batch(mparams, voltage, current, dtheta, out):
    for n in range(voltage.shape[0]):
        motor_current_rate(mparams, voltage[n], current[n], dtheta[n], out[n])


@dataclass(frozen=True)
class DCMotor:
    """A brushed DC motor behind a rigid, backlash-free gearbox, SI units.

    Parameters
    ----------
    resistance : float
        Armature (terminal) resistance ``R_a`` [Ω] > 0.
    inductance : float
        Armature inductance ``L`` [H] > 0.
    torque_constant : float
        ``K_m`` [N m/A] > 0, motor side.
    back_emf_constant : float
        ``K_b`` [V s/rad] > 0, motor side (equal to ``K_m`` for an ideal motor).
    gear_ratio : float
        ``K_r = θ_m / θ`` > 0 [-].
    rotor_inertia : float
        Rotor (and gearbox input) inertia on the motor side [kg m²] >= 0.
    nominal_voltage : float or None
        Rated supply voltage [V] > 0, for reference.
    mode : DriveMode
        ``DriveMode.TORQUE`` (ideal current loop, default) or ``DriveMode.VOLTAGE``.
    name : str
        Label.

    Raises
    ------
    ValueError
        A value is not finite or out of range, or ``mode`` is not a :class:`DriveMode`.
    """

    resistance: float
    inductance: float
    torque_constant: float
    back_emf_constant: float
    gear_ratio: float = 1.0
    rotor_inertia: float = 0.0
    nominal_voltage: float | None = None
    mode: DriveMode = DriveMode.TORQUE
    name: str = "custom"

    def __post_init__(self) -> None:
        positive(self.resistance, "DCMotor.resistance", unit="ohm")
        positive(self.inductance, "DCMotor.inductance", unit="H")
        positive(self.torque_constant, "DCMotor.torque_constant", unit="N m/A")
        positive(self.back_emf_constant, "DCMotor.back_emf_constant", unit="V s/rad")
        positive(self.gear_ratio, "DCMotor.gear_ratio")
        nonnegative(self.rotor_inertia, "DCMotor.rotor_inertia", unit="kg m^2")
        if self.nominal_voltage is not None:
            positive(self.nominal_voltage, "DCMotor.nominal_voltage", unit="V")
        if not isinstance(self.mode, DriveMode):
            raise ValueError(
                f"DCMotor.mode must be a DriveMode ({', '.join(m.name for m in DriveMode)}), "
                f"got {self.mode!r}"
            )

    @property
    def reflected_inertia(self) -> float:
        """Rotor inertia seen at the joint, ``K_r² J_m`` [kg m²]: add it to
        ``DeltaRobot.motor_inertia`` (see :meth:`fit_to`)."""
        return self.gear_ratio**2 * self.rotor_inertia

    @property
    def torque_gain(self) -> float:
        """``K_r K_m`` [N m/A], joint torque per ampere."""
        return self.gear_ratio * self.torque_constant

    def with_mode(self, mode: DriveMode) -> DCMotor:
        """A copy driven in ``mode``."""
        return replace(self, mode=mode)

    def fit_to(self, robot: DeltaRobot, *, replace_inertia: bool = True) -> DeltaRobot:
        """``robot`` with this motor's reflected inertia as its joint-side motor inertia.

        ``replace_inertia=False`` adds it to the robot's ``motor_inertia`` instead (when
        that already holds other joint-side inertia, e.g. a coupling).
        """
        base = 0.0 if replace_inertia else robot.motor_inertia
        return robot.replace(motor_inertia=base + self.reflected_inertia)

    def params(self) -> FloatArray:
        """Parameter vector for the motor kernels, shape (N_MOTOR_PARAMS,)."""
        return MOTOR.vector(
            resistance=self.resistance,
            inductance=self.inductance,
            torque_constant=self.torque_constant,
            back_emf=self.back_emf_constant,
            gear_ratio=self.gear_ratio,
            mode=float(self.mode),
        )

    def current_rate(
        self, voltage: ArrayLike, current: ArrayLike, theta_dot: ArrayLike
    ) -> FloatArray:
        """Armature current derivative [A/s] in voltage mode, broadcast shape (..., 3).

        Parameters
        ----------
        voltage : array_like [V]; current : array_like [A]; theta_dot : array_like,
            joint-side rate [rad/s]; each of shape (..., 3) or broadcastable to it.

        Raises
        ------
        ValueError
            Inputs that do not broadcast to (..., 3) or are not finite.
        """
        v, i, w = np.broadcast_arrays(
            *(np.asarray(x, dtype=float) for x in (voltage, current, theta_dot))
        )
        if v.ndim == 0 or v.shape[-1] != 3 or not all(np.isfinite(x).all() for x in (v, i, w)):
            raise ValueError(
                f"voltage, current, theta_dot must be finite and broadcast to shape (..., 3), "
                f"got shape {v.shape}"
            )
        flat = [np.ascontiguousarray(x.reshape(-1, 3)) for x in (v, i, w)]
        out = np.empty_like(flat[0])
        _current_rate_batch(self.with_mode(DriveMode.VOLTAGE).params(), *flat, out)
        return out.reshape(v.shape)

    def joint_torque(self, current: ArrayLike) -> FloatArray:
        """Joint torque ``K_r K_m i`` [N m] for armature currents [A], same shape."""
        return self.torque_gain * np.asarray(current, dtype=float)

    def current_for_torque(self, tau: ArrayLike) -> FloatArray:
        """Armature current [A] that gives the joint torque ``tau`` [N m], same shape."""
        return np.asarray(tau, dtype=float) / self.torque_gain


# --- presets -----------------------------------------------------------------------

GCM2 = 1e-7  # kg m^2 per g cm^2

#: maxon RE 40, order no. 148877 (Ø40 mm, graphite brushes, 150 W, 48 V winding), and the
#: maxon GP 42 C planetary gearhead order no. 203120 (3 stages, 343/8 = 42.875:1).
#: Values from maxon's catalogue data sheets as tabulated in the public Motor-Gearbox
#: Database, github.com/ekrimsk/MGDB, Maxon/maxon_motors.csv row MM_148877 and
#: Maxon/maxon_gearboxes.csv row MM_203120 (commit 17337fa252e185399281ae5ac39902b5b256a8af);
#: the motor row agrees with maxon's "Values at nominal voltage" sheet for 148877
#: (1.13 ohm, 0.33 mH, 60.3 mNm/A, 158 rpm/V, 137 g cm^2, 7590 rpm, 68.6 mA,
#: stall 2560 mNm / 42.4 A, mechanical time constant 4.28 ms). The data-sheet values
#: that the model does not use are kept for the tests' cross-checks.
MAXON_RE40_148877 = {
    "nominal_voltage": 48.0,  # V
    "terminal_resistance": 1.13,  # ohm
    "terminal_inductance": 0.33e-3,  # H
    "torque_constant": 60.3e-3,  # N m/A
    "speed_constant": 158.0 * RPM,  # rad/s per V
    "rotor_inertia": 137.0 * GCM2,  # kg m^2
    "no_load_speed": 7590.0 * RPM,  # rad/s at nominal voltage
    "stall_current": 42.4,  # A
    "stall_torque": 2.560,  # N m
    "mechanical_time_constant": 4.28e-3,  # s
}
MAXON_GP42C_203120 = {
    "ratio": 42.875,  # 343/8, three stages
    "input_inertia": 15.0 * GCM2,  # kg m^2, at the gearhead input
    "max_continuous_torque": 15.0,  # N m, output
    "max_intermittent_torque": 22.0,  # N m, output
}


def maxon_re40_gp42c() -> DCMotor:
    """maxon RE 40 (148877, 48 V) on a GP 42 C 42.875:1 gearhead (203120), torque mode.

    ``rotor_inertia`` is the rotor plus the gearhead's input inertia, 152 g cm², which
    reflects to 0.0279 kg m² at the joint. See :data:`MAXON_RE40_148877` for the source.
    """
    m, g = MAXON_RE40_148877, MAXON_GP42C_203120
    return DCMotor(
        resistance=m["terminal_resistance"],
        inductance=m["terminal_inductance"],
        torque_constant=m["torque_constant"],
        back_emf_constant=1.0 / m["speed_constant"],
        gear_ratio=g["ratio"],
        rotor_inertia=m["rotor_inertia"] + g["input_inertia"],
        nominal_voltage=m["nominal_voltage"],
        name="maxon-re40-gp42c",
    )


_MOTORS = {"maxon-re40-gp42c": maxon_re40_gp42c}
#: names accepted by :func:`motor_preset`
MOTOR_NAMES: tuple[str, ...] = tuple(_MOTORS)


def motor_preset(name: str) -> DCMotor:
    """The motor preset called ``name`` (one of :data:`MOTOR_NAMES`).

    Raises
    ------
    ValueError
        ``name`` is unknown.
    """
    try:
        return _MOTORS[name]()
    except KeyError:
        raise ValueError(
            f"unknown motor preset {name!r}; choose one of {', '.join(MOTOR_NAMES)}"
        ) from None
