"""The drive chain of one joint as a record: :class:`Drive` (amplifier, motor, gear, encoder).

All SI. Angles, rates and torques of the gear and the encoder are on the link side (the
motor's divided, or multiplied, by the ratio ``N``) unless the field says "motor side".
:meth:`Drive.params` is the vector that the kernels of :mod:`deltarobot.drive._kernels`
read (layout :data:`~deltarobot.drive._kernels.DRIVE`); docs/drive.md gives the model's
equations and the presets (:func:`deltarobot.drive.presets.drive_preset`) their sources.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._validate import checked, positive
from ._kernels import DRIVE

FloatArray = NDArray[np.float64]

#: the preset name of today's torque mode (the drive chain is not in the loop)
IDEAL = "ideal"

#: the parameters of a drive, in the order of :data:`~deltarobot.drive._kernels.DRIVE`
#: (every entry of it but ``active``, which :attr:`Drive.ideal` gives)
PARAMETER_NAMES: tuple[str, ...] = tuple(n for n in DRIVE.names if n != "active")


@dataclass(frozen=True)
@checked(
    """
    ratio                | > 0          | –
    efficiency           | in (0, 1]    | –
    backdrive_efficiency | in (0, 1]    | –
    backlash             | >= 0         | rad
    stiffness            | > 0          | N m/rad
    gear_damping         | >= 0         | N m s/rad
    resistance           | > 0          | ohm
    inductance           | > 0          | H
    torque_constant      | > 0          | N m/A
    back_emf_constant    | > 0          | V s/rad
    rotor_inertia        | > 0          | kg m^2
    motor_viscous        | >= 0         | N m s/rad
    motor_coulomb        | >= 0         | N m
    voltage              | > 0          | V
    peak_current         | > 0          | A
    continuous_current   | > 0          | A
    current_bandwidth    | > 0          | Hz
    encoder_counts       | integer >= 0 | –
    velocity_filter      | >= 0         | Hz
    notch_frequency      | >= 0         | Hz
    notch_damping        | > 0          | –
    """,
    label="drive.{field}",
)
class Drive:
    """One joint's drive chain: amplifier, motor, gear and motor-shaft encoder, SI units.

    ``preset = "ideal"`` (the default) is today's torque mode: the commanded joint torque
    acts on the link at once and no other field acts; it takes none (every other field
    keeps its default, else ``ValueError``). Any other ``preset`` is the label of a real
    drive: a name of :data:`~deltarobot.drive.presets.DRIVE_NAMES` it was built from, or
    one of your own (``"custom"``). Build one with
    :func:`~deltarobot.drive.presets.drive_preset` and vary it with
    :func:`dataclasses.replace`.

    Parameters
    ----------
    preset : str
        ``"ideal"``, or the label of the drive.
    ratio : float
        Gear ratio ``N`` = motor angle / link angle, > 0.
    efficiency, backdrive_efficiency : float
        Gear efficiency ``η`` when the motor drives the link, ``η_b`` when the link drives
        the motor back, each in (0, 1].
    backlash : float
        Total play ``b`` of the gear [rad], link side, >= 0 (a dead zone of ±b/2).
    stiffness : float
        Torsional stiffness ``k`` of the gear [N m/rad], link side, finite > 0.
    gear_damping : float
        Damping ``c`` of the gear's deflection rate [N m s/rad], link side, >= 0.
    resistance, inductance : float
        Winding ``R`` [Ω] and ``L`` [H], > 0 (a PMSM as its DC-equivalent).
    torque_constant, back_emf_constant : float
        ``k_t`` [N m/A] and ``k_e`` [V s/rad], motor side, > 0.
    rotor_inertia : float
        ``J_m`` [kg m²], motor side: the rotor plus the gear's input, > 0.
    motor_viscous, motor_coulomb : float
        The motor's friction, motor side: viscous [N m s/rad] and Coulomb [N m], >= 0.
    voltage : float
        Bus voltage [V], > 0: the winding voltage stays within ±voltage.
    peak_current, continuous_current : float
        The amplifier's current limit [A] (the command is clamped to ±peak_current) and
        the thermal rating [A] that the RMS current is compared with, > 0, continuous <=
        peak.
    current_bandwidth : float
        Bandwidth ``f_c`` [Hz] of the closed current loop (first order), > 0.
    encoder_counts : int
        Encoder counts per motor revolution, >= 0 (0: the exact angle).
    velocity_filter : float
        Cut-off [Hz] of the first-order low-pass on the rate estimated from the encoder,
        >= 0 (0: the raw difference of quantised angles).
    notch_frequency, notch_damping : float
        The notch filter on the torque command, as a servo drive has one against the
        gear's resonance (see :meth:`gear_frequency`): its centre [Hz], >= 0 (0: none),
        below half the control rate, and the damping ratio ζ > 0 of its poles, which
        sets its width (the gain is 0 at the centre, −3 dB about ζ·centre either side).

    Raises
    ------
    ValueError
        A field outside its range (the message names the field, the bound and the
        value), continuous_current above peak_current, or parameters given to the ideal
        drive.
    """

    preset: str = IDEAL
    ratio: float = 1.0
    efficiency: float = 1.0
    backdrive_efficiency: float = 1.0
    backlash: float = 0.0
    stiffness: float = 1.0
    gear_damping: float = 0.0
    resistance: float = 1.0
    inductance: float = 1.0
    torque_constant: float = 1.0
    back_emf_constant: float = 1.0
    rotor_inertia: float = 1.0
    motor_viscous: float = 0.0
    motor_coulomb: float = 0.0
    voltage: float = 1.0
    peak_current: float = 1.0
    continuous_current: float = 1.0
    current_bandwidth: float = 1.0
    encoder_counts: int = 0
    velocity_filter: float = 0.0
    notch_frequency: float = 0.0
    notch_damping: float = 0.5

    def __post_init__(self) -> None:
        if not (isinstance(self.preset, str) and self.preset.strip()):
            raise ValueError(f"drive.preset must be a non-empty name, got {self.preset!r}")
        if self.continuous_current > self.peak_current:
            raise ValueError(
                f"drive.continuous_current must be <= drive.peak_current "
                f"({self.peak_current:g} A), got {self.continuous_current:g} A"
            )
        if self.preset == IDEAL:
            given = [n for n in PARAMETER_NAMES if getattr(self, n) != _DEFAULTS[n]]
            if given:
                raise ValueError(
                    f"drive.preset 'ideal' is torque mode and takes no drive parameters, got "
                    f"{', '.join(given)}; name a drive preset (deltarobot.DRIVE_NAMES) or "
                    "a label of your own such as 'custom' to set them"
                )

    @property
    def ideal(self) -> bool:
        """Whether this is the ideal drive (torque mode: the chain is not in the loop)."""
        return self.preset == IDEAL

    def params(self) -> FloatArray:
        """The parameter vector of the drive kernels (layout ``DRIVE``, size ``N_DRIVE``):
        ``active`` 1 and the fields; all zeros (``active`` 0) for the ideal drive."""
        if self.ideal:
            return DRIVE.zeros()
        return DRIVE.vector(active=1.0, **{n: float(getattr(self, n)) for n in PARAMETER_NAMES})

    def parameters(self) -> dict[str, float | int]:
        """The fields other than ``preset`` by name (the ``[drive]`` keys of a scenario)."""
        return {n: getattr(self, n) for n in PARAMETER_NAMES}

    # --- derived values (the ideal drive's are the torque-mode limits) -----------------

    @property
    def reflected_inertia(self) -> float:
        """Motor-side inertia seen at the link, ``J_m N²`` [kg m²] (0 for the ideal drive)."""
        return 0.0 if self.ideal else self.rotor_inertia * self.ratio**2

    @property
    def encoder_quantum(self) -> float:
        """One encoder count at the link, ``2π / (counts N)`` [rad]; 0 for an exact angle
        (``encoder_counts = 0``) and for the ideal drive."""
        if self.ideal or self.encoder_counts == 0:
            return 0.0
        return 2.0 * math.pi / (self.encoder_counts * self.ratio)

    @property
    def stall_torque(self) -> float:
        """Link torque at the peak current through the forward efficiency,
        ``N k_t i_peak η`` [N m] (inf for the ideal drive)."""
        if self.ideal:
            return math.inf
        return self.ratio * self.torque_constant * self.peak_current * self.efficiency

    @property
    def continuous_torque(self) -> float:
        """Link torque at the continuous current, ``N k_t i_cont η`` [N m] (inf if ideal)."""
        if self.ideal:
            return math.inf
        return self.ratio * self.torque_constant * self.continuous_current * self.efficiency

    @property
    def no_load_speed(self) -> float:
        """Link rate at which the back-EMF takes the whole bus voltage,
        ``voltage / (k_e N)`` [rad/s] (inf for the ideal drive)."""
        if self.ideal:
            return math.inf
        return self.voltage / (self.back_emf_constant * self.ratio)

    @property
    def current_time_constant(self) -> float:
        """Time constant of the closed current loop, ``1 / (2π f_c)`` [s] (0 if ideal)."""
        return 0.0 if self.ideal else 1.0 / (2.0 * math.pi * self.current_bandwidth)

    @property
    def electrical_time_constant(self) -> float:
        """The winding's own ``L / R`` [s] (0 for the ideal drive)."""
        return 0.0 if self.ideal else self.inductance / self.resistance

    def gear_frequency(self, link_inertia: float) -> float:
        """Natural frequency [Hz] of the two-mass joint in contact: the reflected rotor
        ``J_m' = J_m N²`` against ``link_inertia`` ``J_l`` [kg m²] > 0 through the gear's
        stiffness, ``√(k (1/J_m' + 1/J_l)) / 2π`` (inf for the ideal drive).

        Raises
        ------
        ValueError
            ``link_inertia`` not a finite number > 0.
        """
        j_eff = self._effective_inertia(link_inertia)
        return math.inf if self.ideal else math.sqrt(self.stiffness / j_eff) / (2.0 * math.pi)

    def damping_ratio(self, link_inertia: float) -> float:
        """Damping ratio of that mode from the gear's damping alone,
        ``c / (2 √(k J_eff))`` with ``J_eff = J_m' J_l / (J_m' + J_l)`` (0 if ideal).

        Raises
        ------
        ValueError
            ``link_inertia`` not a finite number > 0.
        """
        j_eff = self._effective_inertia(link_inertia)
        return 0.0 if self.ideal else self.gear_damping / (2.0 * math.sqrt(self.stiffness * j_eff))

    def _effective_inertia(self, link_inertia: float) -> float:
        """``J_m' J_l / (J_m' + J_l)`` [kg m²] of the two-mass joint (0 for the ideal drive).

        Raises
        ------
        ValueError
            ``link_inertia`` not a finite number > 0.
        """
        j_l = positive(link_inertia, "link_inertia", unit="kg m^2")
        j_m = self.reflected_inertia
        return j_m * j_l / (j_m + j_l) if j_m > 0 else 0.0

    def replace(self, **changes: object) -> Drive:
        """A copy with ``changes`` (:func:`dataclasses.replace`), validated again."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


_DEFAULTS = {f.name: f.default for f in dataclasses.fields(Drive)}
