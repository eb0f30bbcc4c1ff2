"""Named drives, each with the provenance of its numbers: :func:`drive_preset`, :data:`DRIVE_NAMES`.

Where a number is a catalogue value the docstring says whose; where it is our engineering
estimate it says so and names the class of product it is typical of. docs/drive.md has
the same as a table.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ..dynamics.actuators import MAXON_GP42C_203120, MAXON_RE40_148877
from ..units import ARCMIN, DEGREE
from .model import IDEAL, Drive

#: maxon RE 40 148877 data that :data:`~deltarobot.dynamics.actuators.MAXON_RE40_148877`
#: does not hold, from the same source (the public Motor-Gearbox Database,
#: github.com/ekrimsk/MGDB, Maxon/maxon_motors.csv row MM_148877, commit 17337fa2):
#: the no-load current and the two thermal resistances; the 155 °C winding limit of
#: maxon's RE (graphite brush) data sheets.
RE40_EXTRA = {
    "no_load_current": 68.6e-3,  # A, at the nominal 48 V
    "thermal_resistance_housing": 4.65,  # K/W, housing to ambient (Rth2)
    "thermal_resistance_winding": 1.93,  # K/W, winding to housing (Rth1)
    "max_winding_temperature": 155.0,  # °C
}
#: ambient temperature [°C] and copper's resistance coefficient [1/K] for the rating
AMBIENT = 25.0
COPPER_ALPHA = 0.0039

#: the maxon amplifier of the thesis-class drives: a 4-quadrant PWM servo controller of
#: the maxon ESCON 50/5 class (10–50 V supply, 5 A continuous, 15 A peak output current)
ESCON_PEAK_CURRENT = 15.0  # A
#: the bus voltage of the 48 V RE 40 winding (148877's nominal voltage)
MAXON_BUS_VOLTAGE = MAXON_RE40_148877["nominal_voltage"]

#: link-side inertia [kg m²] that each joint's gear works against at the home pose
#: q = 0: the robot's mass matrix M(0)[0, 0] without its own ``motor_inertia`` (the rotor
#: is the drive's motor side), for the presets' gear damping; tests recompute them
THESIS_LINK_INERTIA = 0.036385
RL5_LINK_INERTIA = 0.95240
#: damping ratio of the gear mode that the presets' ``gear_damping`` gives at that pose:
#: our estimate, typical of the few per cent measured on geared servo joints
GEAR_DAMPING_RATIO = 0.05


def backdrive_estimate(efficiency: float) -> float:
    """The back-driven efficiency ``2 - 1/η`` of a gear whose meshing friction gives the
    forward efficiency ``η`` (first order in the loss: the same friction torque opposes
    the power flow both ways). An estimate: catalogues give the forward value only."""
    return 2.0 - 1.0 / efficiency


def gear_damping(stiffness: float, rotor: float, link: float, zeta: float) -> float:
    """``c = 2 ζ √(k J_eff)``, ``J_eff = J_m' J_l / (J_m' + J_l)`` [N m s/rad]: the gear
    damping that gives the two-mass mode of the reflected ``rotor`` inertia against the
    ``link`` inertia the damping ratio ``zeta``."""
    return 2.0 * zeta * math.sqrt(stiffness * rotor * link / (rotor + link))


def re40_continuous_current() -> float:
    """Thermal rating [A] of the RE 40 148877: the current whose copper loss at the hot
    resistance heats the winding from 25 °C to 155 °C through Rth1 + Rth2,
    ``√(ΔT / ((Rth1 + Rth2) R (1 + α ΔT)))`` = 3.41 A (maxon's nominal current is a
    little lower, as it also counts the no-load losses)."""
    x, m = RE40_EXTRA, MAXON_RE40_148877
    rise = x["max_winding_temperature"] - AMBIENT
    hot = m["terminal_resistance"] * (1.0 + COPPER_ALPHA * rise)
    rth = x["thermal_resistance_housing"] + x["thermal_resistance_winding"]
    return math.sqrt(rise / (rth * hot))


def _re40(preset: str, *, efficiency: float, backlash: float, stiffness: float) -> Drive:
    """The RE 40 148877 with its amplifier behind a gear of the GP 42 C's ratio and input
    inertia, with the given gear data."""
    m, g = MAXON_RE40_148877, MAXON_GP42C_203120
    rotor = m["rotor_inertia"] + g["input_inertia"]
    ratio = g["ratio"]
    return Drive(
        preset=preset,
        ratio=ratio,
        efficiency=efficiency,
        backdrive_efficiency=backdrive_estimate(efficiency),
        backlash=backlash,
        stiffness=stiffness,
        gear_damping=gear_damping(
            stiffness, rotor * ratio**2, THESIS_LINK_INERTIA, GEAR_DAMPING_RATIO
        ),
        resistance=m["terminal_resistance"],
        inductance=m["terminal_inductance"],
        torque_constant=m["torque_constant"],
        back_emf_constant=m["torque_constant"],  # one constant: see maxon_re40_gp42c
        rotor_inertia=rotor,
        motor_viscous=0.0,
        motor_coulomb=m["torque_constant"] * RE40_EXTRA["no_load_current"],
        voltage=MAXON_BUS_VOLTAGE,
        peak_current=ESCON_PEAK_CURRENT,
        continuous_current=re40_continuous_current(),
        current_bandwidth=1500.0,
        encoder_counts=4096,
        velocity_filter=200.0,
    )


def ideal() -> Drive:
    """Today's torque mode: the commanded joint torque acts on the link at once."""
    return Drive(preset=IDEAL)


def maxon_re40_gp42c() -> Drive:
    """The thesis's motor on the catalogue gearhead: maxon RE 40 148877 (48 V) with the
    GP 42 C 203120 planetary gearhead, 42.875:1, three stages.

    Sources. Motor (R 1.13 Ω, L 0.33 mH, k_t 60.3 mN m/A, rotor 137 g cm²) and gearhead
    (ratio, input inertia 15 g cm²): the catalogue values of
    :data:`~deltarobot.dynamics.actuators.MAXON_RE40_148877` and ``MAXON_GP42C_203120``.
    The back-EMF constant is k_t itself: the sheet's speed constant 158 rpm/V gives
    60.44 mV s/rad, the same constant within its rounding (0.23 %), and one constant
    keeps the power balance (electrical = copper + shaft + magnetic) exact.
    Gear efficiency 0.72 and backlash 1.0°: maxon's catalogue page of the GP 42 C
    (maximum efficiency of the three-stage versions; "average backlash no-load" 1°).
    Motor friction: the no-load current 68.6 mA times k_t (4.1 mN m), taken as Coulomb.
    Continuous current: :func:`re40_continuous_current` (3.41 A, from the data sheet's
    thermal resistances). Amplifier: an ESCON 50/5-class servo controller, 15 A peak, on
    a 48 V bus; current-loop bandwidth 1.5 kHz (our choice within the 1–2 kHz of PWM
    amplifiers of that class). Encoder: 4,096 counts per motor turn (a 1,024-line
    incremental encoder read in quadrature, as maxon's MR/ENC encoders of that class);
    rate low-pass at 200 Hz (our choice).

    Estimates (no catalogue figure): the back-driven efficiency (:func:`backdrive_estimate`,
    0.61); the torsional stiffness 3,000 N m/rad (0.87 N m/arcmin at the output),
    typical of 40–42 mm catalogue planetary gearheads (maxon GP, Neugart PLE 40 class);
    the gear damping (5 % of critical on the thesis arm, :data:`GEAR_DAMPING_RATIO`).
    """
    return _re40("maxon-re40-gp42c", efficiency=0.72, backlash=1.0 * DEGREE, stiffness=3000.0)


def maxon_re40_precision() -> Drive:
    """The same motor and amplifier behind a precision planetary gear of the same ratio
    (42.875:1, two stages), the drive of the ``thesis-circle-drive`` scenario.

    Sources as :func:`maxon_re40_gp42c` for the motor, amplifier and encoder; the gear's
    input inertia is kept at the GP 42 C's 15 g cm². Gear: backlash 3 arcmin, the
    standard class of precision planetary gearheads (≤ 3 arcmin; economy planetaries are
    15–30 arcmin); efficiency 0.94, typical of two-stage precision planetaries (0.94–0.97
    is what their catalogues give, the higher for one stage). Estimates: the stiffness
    10,000 N m/rad (2.9 N m/arcmin), typical of precision planetaries of 60–70 mm frame
    rated for some 20 N m (WITTENSTEIN alpha SP+/NP, Neugart PLN class); the back-driven
    efficiency (0.936) and the gear damping as for the GP 42 C.
    """
    return _re40("maxon-re40-precision", efficiency=0.94, backlash=3.0 * ARCMIN, stiffness=10_000.0)


#: the servo of :func:`am8063_planetary`: the numbers of the issue for a Beckhoff AM8063-
#: class synchronous servomotor
AM8063 = {
    "standstill_torque": 29.0,  # N m
    "peak_torque": 111.0,  # N m
    "rated_speed": 1500.0,  # rpm
    "torque_constant": 3.33,  # N m/A
}
#: the ratio chosen for the Autonox RL5 (see :func:`am8063_planetary`)
RL5_RATIO = 10.0


def am8063_planetary() -> Drive:
    """An industrial drive sized for the Autonox RL5 (``autonox-rl5-1450`` robot): a
    Beckhoff AM8063-class servomotor on an AX5000-class amplifier, behind a one-stage
    precision planetary gear of ratio 10.

    Sources. Motor: the issue's AM8063-class data, 29 N m standstill, 111 N m peak,
    1,500 rpm rated, 3.33 N m/A (:data:`AM8063`); hence the continuous current
    29 / 3.33 = 8.71 A and the peak 111 / 3.33 = 33.3 A. Bus: 565 V, the DC link of an
    amplifier on 3 × 400 V mains (√2 · 400 V); with k_e = k_t (the DC-equivalent of a
    PMSM in SI) the back-EMF at 1,500 rpm is 523 V, just within it, as a motor rated for
    400 V mains is wound. Current-loop bandwidth 2 kHz: the AX5000's current loop runs
    at 16 kHz (62.5 µs), and a closed bandwidth of about 2 kHz is our estimate for it.
    Encoder: 2^20 counts per turn, a 20-bit absolute encoder (the issue's 17–24 bit
    class); rate low-pass at 500 Hz (our choice).

    Ratio 10 (our choice, a standard one-stage ratio): the motor's rotor against the
    RL5's link inertia (0.95 kg m² per joint at the home pose, :data:`RL5_LINK_INERTIA`)
    is then within the servo rule of thumb of a load-to-motor inertia ratio <= 5 (2.9),
    the rated speed gives 15.7 rad/s at the arm (6.6 m/s at the elbow of the 0.42 m arm)
    and the peak torque 1,077 N m, far above the 16 N m of gravity at home. The robot
    preset's own ratio 55 (from the Simscape model it cites, whose motor is not this
    one) would give 2.9 rad/s and 5,900 N m.

    Estimates, typical of the class (no catalogue figure): winding R 1.0 Ω and L 10 mH
    (DC-equivalent: 1.5 times the phase-to-phase values of 29 N m servomotors, L/R =
    10 ms); rotor plus gear input 3.3e-3 kg m² (30 kg cm² rotor, typical of 29 N m
    servomotors, plus 3 kg cm² of gear input); friction 0.3 N m Coulomb (about 1 % of
    the standstill torque: bearings and shaft seal) and 5e-4 N m s/rad viscous. Gear:
    backlash 3 arcmin and efficiency 0.97, typical of one-stage precision planetaries
    (WITTENSTEIN SP+, Neugart PLN class); stiffness 50 N m/arcmin (1.72e5 N m/rad),
    typical of such gears of 140 mm frame; back-driven efficiency and damping as for the
    maxon presets.
    """
    stiffness = 50.0 / ARCMIN
    rotor = 3.3e-3
    kt = AM8063["torque_constant"]
    return Drive(
        preset="am8063-planetary",
        ratio=RL5_RATIO,
        efficiency=0.97,
        backdrive_efficiency=backdrive_estimate(0.97),
        backlash=3.0 * ARCMIN,
        stiffness=stiffness,
        gear_damping=gear_damping(
            stiffness, rotor * RL5_RATIO**2, RL5_LINK_INERTIA, GEAR_DAMPING_RATIO
        ),
        resistance=1.0,
        inductance=10e-3,
        torque_constant=kt,
        back_emf_constant=kt,
        rotor_inertia=rotor,
        motor_viscous=5e-4,
        motor_coulomb=0.3,
        voltage=math.sqrt(2.0) * 400.0,
        peak_current=AM8063["peak_torque"] / kt,
        continuous_current=AM8063["standstill_torque"] / kt,
        current_bandwidth=2000.0,
        encoder_counts=2**20,
        velocity_filter=500.0,
    )


_DRIVES: dict[str, Callable[[], Drive]] = {
    IDEAL: ideal,
    "maxon-re40-gp42c": maxon_re40_gp42c,
    "maxon-re40-precision": maxon_re40_precision,
    "am8063-planetary": am8063_planetary,
}
#: names accepted by :func:`drive_preset`
DRIVE_NAMES: tuple[str, ...] = tuple(_DRIVES)


def drive_preset(name: str) -> Drive:
    """The drive preset called ``name`` (one of :data:`DRIVE_NAMES`).

    Raises
    ------
    ValueError
        ``name`` is unknown.
    """
    try:
        return _DRIVES[name]()
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown drive preset {name!r}; choose one of {', '.join(DRIVE_NAMES)}"
        ) from None
