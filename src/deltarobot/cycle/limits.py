"""What a drive lets the plan use: link torque, link rate and the rotor it must accelerate.

From a :class:`~deltarobot.drive.Drive` (docs/drive.md), per joint, link side:

* motor torque referred to the link, ``τ_m' = N τ_motor = τ / η + N² J_m q̈ + N F_c sign q̇
  + N² b_m q̇``, within ``N k_t i_peak`` (the amplifier's peak current). The gear's loss is
  counted as if the motor always drove the link (``/ η``, also when braking, where the
  back-driven gear would need less): a conservative, linear constraint. So the link
  torque ``τ`` (rigid model, payload included) may reach ``N k_t i_peak η`` (the drive's
  ``stall_torque``) less what accelerating the rotor takes;
* link rate ``|q̇| <= (V − R i_peak) / (k_e N)``: the fastest rate at which the bus still
  drives the peak current through the winding (above it the available torque falls with
  the back-EMF and vanishes at the no-load speed ``V / (k_e N)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._validate import positive, real
from ..drive import Drive


@dataclass(frozen=True)
class DriveLimits:
    """The limits of one joint's drive, link side (module docs); identical for the three.

    Attributes
    ----------
    preset : str
        The drive's preset name.
    ratio, efficiency : float
        ``N`` [-] and ``η`` [-].
    reflected_inertia : float
        ``N² J_m`` [kg m²].
    motor_torque_limit : float
        ``N k_t i_peak`` [N m], the motor torque at the peak current referred to the link
        (times the ``torque_share`` the plan may use).
    coulomb, viscous : float
        The motor's friction referred to the link, ``N F_c`` [N m] and ``N² b_m`` [N m s/rad].
    speed_limit : float
        Link rate limit [rad/s].
    torque_constant : float
        ``k_t`` [N m/A], motor side.
    continuous_current, peak_current : float
        [A].
    torque_share : float
        Share of the peak torque the plan may use [-].
    """

    preset: str
    ratio: float
    efficiency: float
    reflected_inertia: float
    motor_torque_limit: float
    coulomb: float
    viscous: float
    speed_limit: float
    torque_constant: float
    continuous_current: float
    peak_current: float
    torque_share: float = 1.0

    @property
    def torque_limit(self) -> float:
        """Link torque at the peak current through the gear, ``N k_t i_peak η`` [N m]."""
        return self.motor_torque_limit * self.efficiency

    @property
    def motor_shaft_limit(self) -> float:
        """``k_t i_peak`` [N m], the peak torque on the motor shaft."""
        return self.motor_torque_limit / self.ratio

    def summary(self) -> dict[str, float | str]:
        """The limits as plain numbers (cycle.json's ``limits``)."""
        return {
            "drive": self.preset,
            "ratio": self.ratio,
            "efficiency": self.efficiency,
            "reflected_inertia_kg_m2": self.reflected_inertia,
            "motor_torque_limit_Nm": self.motor_shaft_limit,
            "speed_limit_motor_rpm": self.speed_limit * self.ratio * 60.0 / (2.0 * math.pi),
            "peak_current_A": self.peak_current,
            "continuous_current_A": self.continuous_current,
        }


def drive_limits(
    drive: Drive, *, speed_limit: float | None = None, torque_share: float = 1.0
) -> DriveLimits:
    """The :class:`DriveLimits` of ``drive`` (module docs).

    Parameters
    ----------
    drive : Drive
        A real drive (not ``ideal``, which has no limits to plan against).
    speed_limit : float, optional
        Link rate limit [rad/s] in place of the bus-voltage one.
    torque_share : float
        Share of the peak torque the plan may use, in (0, 1]: the rest is left to the
        feedback of the controller that tracks it (the speed limit stays the one at the
        peak current).

    Raises
    ------
    ValueError
        ``drive`` is ideal or not a Drive, the bus cannot drive the peak current even at
        rest, ``speed_limit`` is not a finite number > 0 or ``torque_share`` not in (0, 1].
    """
    if not isinstance(drive, Drive):
        raise ValueError(f"drive must be a deltarobot Drive, got {drive!r}")
    if drive.ideal:
        raise ValueError(
            "drive must be a real drive (e.g. 'maxon-re40-precision', 'am8063-planetary'), "
            "not 'ideal': an ideal torque source has no limits to plan against"
        )
    n = drive.ratio
    headroom = drive.voltage - drive.resistance * drive.peak_current
    if speed_limit is None:
        if headroom <= 0:
            raise ValueError(
                f"drive {drive.preset!r}: the bus ({drive.voltage} V) cannot drive the peak "
                f"current {drive.peak_current} A through {drive.resistance} Ω even at rest"
            )
        rate = headroom / (drive.back_emf_constant * n)
    else:
        rate = positive(speed_limit, "speed_limit", unit="rad/s")
    share = real(torque_share, "torque_share", low=0.0, high=1.0, low_open=True)
    return DriveLimits(
        preset=drive.preset,
        ratio=n,
        efficiency=drive.efficiency,
        reflected_inertia=drive.reflected_inertia,
        motor_torque_limit=share * n * drive.torque_constant * drive.peak_current,
        coulomb=n * drive.motor_coulomb,
        viscous=n * n * drive.motor_viscous,
        speed_limit=rate,
        torque_constant=drive.torque_constant,
        continuous_current=drive.continuous_current,
        peak_current=drive.peak_current,
        torque_share=share,
    )
