"""Named robots, each with the provenance of its numbers.

Every preset is a function returning a fresh :class:`~deltarobot.robot.DeltaRobot`;
:func:`get` looks one up by name and :data:`NAMES` lists them.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from .robot import SQRT3, DeltaRobot
from .units import INCH


def thesis() -> DeltaRobot:
    """The thesis robot, Table 5.1 converted from inches to metres.

    f = 27.30 in, e = 7.79 in, rf = 14.50 in, re = 26.79 in, m_a = 0.09 kg,
    m_b = 0.12 kg, m_c = 0.05 kg, g = 9.81 m/s^2. Appendix D's motor inertia
    ``Im = 15`` and damping ``cd = 1`` are read in its kg-inch units:
    15 kg in^2 = 9.677e-3 kg m^2 and 1 kg in^2/s = 6.452e-4 N m s/rad.
    """
    return DeltaRobot(
        f=27.30 * INCH,
        e=7.79 * INCH,
        rf=14.50 * INCH,
        re=26.79 * INCH,
        m_arm=0.09,
        m_rod=0.12,
        m_platform=0.05,
        motor_inertia=15.0 * INCH**2,
        damping=1.0 * INCH**2,
        gravity=9.81,
        name="thesis",
    )


def clavel1991() -> DeltaRobot:
    """R. Clavel's DELTA prototype (EPFL thesis no. 925, 1991).

    Numbers as cited by ``Parameters_DELTA.m`` of the thesis's source repository:
    upper arm 0.2 m, forearm 0.4 m, base-minus-platform radius 0.63 x upper arm,
    arm 0.1 kg, elbow 0.018 kg, forearm 0.045 kg (one parallelogram: 0.0225 kg per
    rod), platform 0.1 kg. Only the radius difference is given, which is all the
    kinematics and dynamics depend on; the platform radius 0.05 m is our assumption
    (it only changes drawings and the multibody model's layout). Motor inertia and
    damping are not given; we take a small direct-drive rotor, 1e-4 kg m^2, and none.
    """
    r = 0.05
    big_r = r + 0.63 * 0.2
    return DeltaRobot(
        f=2 * SQRT3 * big_r,
        e=2 * SQRT3 * r,
        rf=0.2,
        re=0.4,
        m_arm=0.1,
        m_rod=0.045 / 2,
        m_platform=0.1,
        m_elbow=0.018,
        motor_inertia=1e-4,
        damping=0.0,
        rod_spacing=0.04,
        name="clavel1991",
    )


def autonox_rl5_1450() -> DeltaRobot:
    """Autonox24 RL5-1450-6kg industrial delta.

    From the public Simscape model of the repository ``testbedCIIRC/delta-robot-public``:
    base radius 0.330 m, upper arm 0.420 m, forearm 1.055 m, platform radius 0.125 m,
    upper-arm mass 3.696 kg, forearm bar 0.525 kg (two per arm), platform 2.916 kg,
    gear ratio 55. Radii are converted to triangle sides (side = 2 sqrt 3 x radius).
    The motor's rotor inertia is not in the model; we assume 5e-5 kg m^2 on the motor
    side, reflected through the ratio squared (55^2) to 0.151 kg m^2 at the joint.
    """
    ratio = 55.0
    return DeltaRobot(
        f=2 * SQRT3 * 0.330,
        e=2 * SQRT3 * 0.125,
        rf=0.420,
        re=1.055,
        m_arm=3.696,
        m_rod=0.525,
        m_platform=2.916,
        motor_inertia=5e-5 * ratio**2,
        damping=0.0,
        rod_spacing=0.1,
        theta_min=-math.pi / 2,
        theta_max=math.pi / 2,
        name="autonox-rl5-1450",
    )


_PRESETS: dict[str, Callable[[], DeltaRobot]] = {
    "thesis": thesis,
    "clavel1991": clavel1991,
    "autonox-rl5-1450": autonox_rl5_1450,
}
NAMES: tuple[str, ...] = tuple(_PRESETS)


def get(name: str) -> DeltaRobot:
    """The preset called ``name``.

    Raises
    ------
    ValueError
        ``name`` is not one of :data:`NAMES`.
    """
    try:
        return _PRESETS[name]()
    except KeyError:
        raise ValueError(
            f"unknown robot preset {name!r}; choose one of {', '.join(NAMES)}"
        ) from None
