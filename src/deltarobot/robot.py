"""Robot parameters: :class:`DeltaRobot`, a frozen dataclass in SI units."""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass

import numpy as np

from .errors import UnreachableError

SQRT3 = math.sqrt(3.0)


@dataclass(frozen=True)
class DeltaRobot:
    """Geometry and mass properties of a 3-RSS Delta robot, SI units throughout.

    Parameters
    ----------
    f, e : float
        Sides of the base and platform equilateral triangles [m]. The actuated joint
        axes lie on the sides of the base triangle, the forearm ends on the sides of
        the platform triangle (thesis Fig. 3.5).
    rf : float
        Upper-arm length, actuated joint to elbow [m].
    re : float
        Forearm (parallelogram) length, elbow to platform [m].
    m_arm : float
        Mass of one upper arm [kg], a uniform rod about its joint.
    m_rod : float
        Mass of one of the two rods of a forearm parallelogram [kg].
    m_platform : float
        Mass of the platform and its payload [kg].
    motor_inertia : float
        Rotor and gearbox inertia reflected at the joint [kg m^2].
    damping : float
        Viscous damping at each joint [N m s/rad].
    gravity : float
        Gravitational acceleration along -z [m/s^2].
    m_elbow : float, optional
        Point mass at each elbow (joint hardware) [kg], default 0.
    rod_spacing : float, optional
        Distance between the two rods of a parallelogram [m]; used for drawing and
        by the multibody plant. Default ``0.1 * re``.
    theta_min, theta_max : float, optional
        Joint limits [rad], ``theta = 0`` horizontal, positive downward.
    torque_limit : float, optional
        Actuator torque limit at the joint [N m]; ``inf`` for none.

    Raises
    ------
    ValueError
        A length is not positive, a mass or inertia is negative, a value is not finite,
        or the geometry cannot be assembled (no pose within the joint limits closes
        all three loops).
    """

    f: float
    e: float
    rf: float
    re: float
    m_arm: float
    m_rod: float
    m_platform: float
    motor_inertia: float = 0.0
    damping: float = 0.0
    gravity: float = 9.81
    m_elbow: float = 0.0
    rod_spacing: float | None = None
    theta_min: float = -math.pi / 2
    theta_max: float = math.pi / 2
    torque_limit: float = math.inf
    name: str = "custom"

    def __post_init__(self) -> None:
        # any real number (numpy scalars included, bool excluded) is stored as a float
        for fld in dataclasses.fields(self):
            value = getattr(self, fld.name)
            if fld.name == "name" or (fld.name == "rod_spacing" and value is None):
                continue
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"DeltaRobot.{fld.name} must be a real number, got {value!r}")
            object.__setattr__(self, fld.name, float(value))
        if not isinstance(self.name, str):
            raise ValueError(f"DeltaRobot.name must be a string, got {self.name!r}")
        for field in ("f", "e", "rf", "re"):
            value = getattr(self, field)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"DeltaRobot.{field} must be a finite length > 0 m, got {value!r}")
        for field in ("m_arm", "m_rod", "m_platform", "motor_inertia", "damping", "m_elbow"):
            value = getattr(self, field)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"DeltaRobot.{field} must be finite and >= 0, got {value!r}")
        if not (math.isfinite(self.gravity) and self.gravity >= 0):
            raise ValueError(
                f"DeltaRobot.gravity must be finite and >= 0 m/s^2, got {self.gravity!r}"
            )
        if self.rod_spacing is None:
            object.__setattr__(self, "rod_spacing", 0.1 * self.re)
        elif not (math.isfinite(self.rod_spacing) and self.rod_spacing > 0):
            raise ValueError(f"DeltaRobot.rod_spacing must be > 0 m, got {self.rod_spacing!r}")
        if not (-math.pi <= self.theta_min < self.theta_max <= math.pi):
            raise ValueError(
                "DeltaRobot joint limits must satisfy -pi <= theta_min < theta_max <= pi, "
                f"got theta_min={self.theta_min!r}, theta_max={self.theta_max!r}"
            )
        if not (self.torque_limit > 0):
            raise ValueError(f"DeltaRobot.torque_limit must be > 0 N m, got {self.torque_limit!r}")
        if self.m_arm + self.motor_inertia + self.m_elbow == 0 and self.m_rod == 0:
            raise ValueError(
                "DeltaRobot needs some joint-side inertia: m_arm, m_rod, m_elbow and "
                "motor_inertia are all zero, so the mass matrix would be singular"
            )
        # Symmetric poses (all three angles equal) put the platform on the axis; the loops
        # close when the forearm reaches the circle of sphere centres.
        theta = np.linspace(self.theta_min, self.theta_max, 721)
        circumradius = np.abs(self.base_radius - self.platform_radius + self.rf * np.cos(theta))
        if not np.any(circumradius < self.re):
            raise ValueError(
                f"DeltaRobot geometry cannot be assembled: forearm re={self.re} m is shorter than "
                f"the smallest reach {circumradius.min():.6g} m of the elbows to the platform axis "
                f"within the joint limits [{self.theta_min}, {self.theta_max}] rad"
            )

    @property
    def base_radius(self) -> float:
        """Distance from the base centre to each actuated joint axis [m], f / (2 sqrt 3)."""
        return self.f / (2.0 * SQRT3)

    @property
    def platform_radius(self) -> float:
        """Distance from the platform centre to each forearm attachment [m], e / (2 sqrt 3)."""
        return self.e / (2.0 * SQRT3)

    @property
    def moving_mass(self) -> float:
        """Lumped translating mass of the thesis model, 3 m_rod + m_platform [kg]."""
        return 3.0 * self.m_rod + self.m_platform

    @property
    def arm_inertia(self) -> float:
        """Thesis I_A (eq. 3.60): motor + arm rod + elbow share of the rods [kg m^2]."""
        return self.motor_inertia + (self.m_arm / 3.0 + self.m_rod + self.m_elbow) * self.rf**2

    def geometry(self) -> np.ndarray:
        """Kernel geometry vector ``[R, r, rf, re]`` [m], shape (4,)."""
        return np.array([self.base_radius, self.platform_radius, self.rf, self.re], dtype=float)

    def replace(self, **changes: float | str | None) -> DeltaRobot:
        """A copy with ``changes`` applied and checked again."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]

    def home_position(self) -> np.ndarray:
        """A central pose of the workspace: the platform on the axis at mid height [m], (3,).

        Raises
        ------
        UnreachableError
            No symmetric pose of the joint range is reachable (cannot happen for a
            robot that passed validation).
        """
        theta = np.linspace(self.theta_min, self.theta_max, 721)
        rho = self.base_radius - self.platform_radius + self.rf * np.cos(theta)
        ok = np.abs(rho) < self.re
        if not np.any(ok):
            raise UnreachableError("no symmetric pose is reachable")
        z = -self.rf * np.sin(theta[ok]) - np.sqrt(self.re**2 - rho[ok] ** 2)
        return np.array([0.0, 0.0, 0.5 * (z.min() + z.max())])
