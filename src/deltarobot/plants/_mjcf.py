"""MJCF generation for the MuJoCo plant: the multibody model of any :class:`DeltaRobot`.

The model is the idealisation of :class:`~deltarobot.dynamics.RigidModel` in multibody
form (see :mod:`deltarobot.plants.mujoco` and ``docs/mujoco.md``). Nothing here imports
MuJoCo.
"""

from __future__ import annotations

import math
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._kinematics_kernels import COS_PHI, SIN_PHI
from ..errors import MissingExtraError
from ..kinematics import forward_kinematics, inverse_kinematics
from ..robot import DeltaRobot

FloatArray = NDArray[np.float64]

#: default physics step [s]: divides the usual control periods (0.25 ms, 1 ms)
DEFAULT_TIMESTEP = 2.5e-4
#: constraint impedance of the connect constraints: (d0, dwidth, width, midpoint, power);
#: d close to 1 makes them nearly hard (the default 0.9 carries only ~90 % of the load
#: at zero violation)
DEFAULT_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
#: axial inertia of the slender rods as a fraction of their transverse inertia [-]
AXIAL_INERTIA_FRACTION = 1e-3
#: platform inertia as m_platform (PLATFORM_GYRATION * r)² [-]; its rotation is held by
#: the parallelograms, so this only sets how it answers constraint errors
PLATFORM_GYRATION = 0.1
#: floor for body masses [kg]: MuJoCo refuses massless moving bodies
_MIN_MASS = 1e-9


class Integrator(StrEnum):
    """MuJoCo integrators, by their MJCF names."""

    RK4 = "RK4"
    EULER = "Euler"
    IMPLICIT = "implicit"
    IMPLICITFAST = "implicitfast"

    @classmethod
    def parse(cls, value: Integrator | str) -> Integrator:
        """``value`` as an :class:`Integrator` (case-insensitive name).

        Raises
        ------
        ValueError
            ``value`` names no MuJoCo integrator.
        """
        if isinstance(value, Integrator):
            return value
        for member in cls:
            if str(value).lower() == member.value.lower():
                return member
        raise ValueError(
            f"integrator must be one of {', '.join(m.value for m in cls)}, got {value!r}"
        )


#: default integrator: semi-implicit Euler, the one fast enough for closed loops at
#: 0.25 ms (RK4 is ~1e4 times more accurate and ~4 times slower; see docs/mujoco.md)
DEFAULT_INTEGRATOR = Integrator.EULER


def _import_mujoco() -> Any:
    try:
        import mujoco
    except ImportError as exc:
        raise MissingExtraError(
            "the MuJoCo plant needs the optional dependency 'mujoco': "
            "pip install 'deltarobot[mujoco]'"
        ) from exc
    return mujoco


# --- geometry of the generated model -------------------------------------------------


def _rot_z(phi: float) -> FloatArray:
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_x(theta: float) -> FloatArray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _mat_to_quat(r: FloatArray) -> FloatArray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    tr = r[0, 0] + r[1, 1] + r[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = [(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s]
    out = np.array(q)
    return out / np.linalg.norm(out)


def _quat_to_mat(q: FloatArray) -> FloatArray:
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


_ROD_AXIS = np.array([0.0, 0.0, -1.0])  # a rod runs along -z of its own frame


def _quat_from_rod_axis(d: FloatArray) -> FloatArray:
    """Shortest rotation (w, x, y, z) taking the rod axis -z onto the unit vector ``d``."""
    w = 1.0 + float(_ROD_AXIS @ d)
    v = np.cross(_ROD_AXIS, d)
    if w < 1e-12:  # d = +z: any half turn about a horizontal axis
        return np.array([0.0, 1.0, 0.0, 0.0])
    q = np.array([w, v[0], v[1], v[2]])
    return q / np.linalg.norm(q)


class _Layout:
    """Frames of the generated model that reset needs to place the chain."""

    def __init__(self, robot: DeltaRobot, theta_build: FloatArray) -> None:
        self.robot = robot
        s = float(robot.rod_spacing)  # type: ignore[arg-type]
        self.leg_rot = [_rot_z(math.atan2(SIN_PHI[i], COS_PHI[i])) for i in range(3)]
        self.joint_pos = [
            self.leg_rot[i] @ np.array([0.0, -robot.base_radius, 0.0]) for i in range(3)
        ]
        self.axis = [self.leg_rot[i][:, 0].copy() for i in range(3)]
        self.theta_build = np.array(theta_build, dtype=float)
        p_build = forward_kinematics(robot, self.theta_build)
        self.p_build = p_build
        # rod bodies: the two sides of each parallelogram, their frames in the arm frame
        self.rod_offset = [np.array([side * 0.5 * s, -robot.rf, 0.0]) for side in (-1.0, 1.0)]
        self.rod_quat0: list[FloatArray] = []
        self.rod_rot0: list[FloatArray] = []
        for i in range(3):
            d_local = self.arm_rot(i, self.theta_build[i]).T @ self.rod_direction(
                i, self.theta_build, p_build
            )
            q = _quat_from_rod_axis(d_local)
            self.rod_quat0.append(q)
            self.rod_rot0.append(_quat_to_mat(q))
        self.platform_site = [
            [
                self.leg_rot[i] @ np.array([side * 0.5 * s, -robot.platform_radius, 0.0])
                for side in (-1.0, 1.0)
            ]
            for i in range(3)
        ]

    def arm_rot(self, i: int, theta: float) -> FloatArray:
        """World orientation of arm ``i``'s body at angle ``theta``."""
        return self.leg_rot[i] @ _rot_x(theta)

    def elbow(self, i: int, theta: float) -> FloatArray:
        return self.joint_pos[i] + self.arm_rot(i, theta) @ np.array([0.0, -self.robot.rf, 0.0])

    def rod_direction(self, i: int, theta: FloatArray, p: FloatArray) -> FloatArray:
        """Unit vector along leg ``i``'s forearm, elbow to platform (both rods are parallel)."""
        attach = p + self.leg_rot[i] @ np.array([0.0, -self.robot.platform_radius, 0.0])
        d = attach - self.elbow(i, float(theta[i]))
        return d / np.linalg.norm(d)


def _fmt(values: ArrayLike) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.atleast_1d(np.asarray(values, dtype=float)))


def build_mjcf(
    robot: DeltaRobot,
    timestep: float = DEFAULT_TIMESTEP,
    integrator: Integrator | str = DEFAULT_INTEGRATOR,
    solref: tuple[float, float] | None = None,
    solimp: tuple[float, float, float, float, float] = DEFAULT_SOLIMP,
) -> str:
    """MJCF text of the multibody model of ``robot``, assembled at its home pose.

    Parameters
    ----------
    robot : DeltaRobot
    timestep : float
        Physics step [s], > 0.
    integrator : Integrator or str
        ``RK4``, ``Euler``, ``implicit`` or ``implicitfast``.
    solref : (float, float), optional
        ``(timeconst [s], dampratio)`` of the connect constraints; default
        ``(2 timestep, 1)``, the stiffest MuJoCo accepts.
    solimp : (5,) floats
        Constraint impedance, default :data:`DEFAULT_SOLIMP`.

    Returns
    -------
    str
        The MJCF document: bodies ``arm{i}``, ``rod{i}{a,b}``, ``platform``; joints
        ``theta{i}`` (hinges), ``ball{i}{a,b}``, ``platform``; six ``connect``
        constraints joining sites ``rod{i}{a,b}_end`` and ``platform{i}{a,b}``
        (``i`` = 1, 2, 3).

    Raises
    ------
    ValueError
        ``timestep`` is not a finite positive number or ``integrator`` is unknown.
    """
    if not (isinstance(timestep, int | float) and math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"timestep must be a finite number > 0 s, got {timestep!r}")
    integ = Integrator.parse(integrator)
    if solref is None:
        solref = (2.0 * timestep, 1.0)
    theta_build = inverse_kinematics(robot, robot.home_position())
    lay = _Layout(robot, theta_build)
    rf, re = robot.rf, robot.re
    thick = 0.02 * re  # drawing radius of the capsules

    # upper arm: uniform rod along -y of its frame plus the elbow point mass
    m_arm = max(robot.m_arm + robot.m_elbow, _MIN_MASS)
    y_c = -(robot.m_arm * 0.5 * rf + robot.m_elbow * rf) / m_arm
    i_arm = (
        robot.m_arm * rf**2 / 12.0
        + robot.m_arm * (0.5 * rf + y_c) ** 2
        + robot.m_elbow * (rf + y_c) ** 2
    )
    i_arm = max(i_arm, _MIN_MASS * rf**2)
    arm_inertia = (i_arm, AXIAL_INERTIA_FRACTION * i_arm, i_arm)
    m_rod = max(robot.m_rod, _MIN_MASS)
    i_rod = m_rod * re**2 / 12.0
    rod_inertia = (i_rod, i_rod, AXIAL_INERTIA_FRACTION * i_rod)
    m_plat = max(robot.m_platform, _MIN_MASS)
    i_plat = m_plat * (PLATFORM_GYRATION * max(robot.platform_radius, 0.1 * re)) ** 2

    lines = [
        f'<mujoco model="delta-{robot.name}">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{timestep:.17g}" integrator="{integ.value}" '
        f'gravity="0 0 {-robot.gravity:.17g}" jacobian="dense">',
        '    <flag contact="disable"/>',
        "  </option>",
        "  <default>",
        '    <geom contype="0" conaffinity="0" group="1"/>',
        f'    <equality solref="{_fmt(solref)}" solimp="{_fmt(solimp)}"/>',
        "  </default>",
        "  <worldbody>",
    ]
    for i in range(3):
        n = i + 1
        quat = _mat_to_quat(lay.arm_rot(i, float(theta_build[i])))
        lines += [
            f'    <body name="arm{n}" pos="{_fmt(lay.joint_pos[i])}" quat="{_fmt(quat)}">',
            f'      <joint name="theta{n}" type="hinge" axis="1 0 0" '
            f'ref="{theta_build[i]:.17g}" armature="{robot.motor_inertia:.17g}" '
            f'damping="{robot.damping:.17g}"/>',
            f'      <inertial pos="0 {y_c:.17g} 0" mass="{m_arm:.17g}" '
            f'diaginertia="{_fmt(arm_inertia)}"/>',
            f'      <geom type="capsule" fromto="0 0 0 0 {-rf:.17g} 0" size="{thick:.6g}"/>',
        ]
        for side, tag in enumerate("ab"):
            lines += [
                f'      <body name="rod{n}{tag}" pos="{_fmt(lay.rod_offset[side])}" '
                f'quat="{_fmt(lay.rod_quat0[i])}">',
                f'        <joint name="ball{n}{tag}" type="ball"/>',
                f'        <inertial pos="0 0 {-0.5 * re:.17g}" mass="{m_rod:.17g}" '
                f'diaginertia="{_fmt(rod_inertia)}"/>',
                f'        <geom type="capsule" fromto="0 0 0 0 0 {-re:.17g}" '
                f'size="{0.5 * thick:.6g}"/>',
                f'        <site name="rod{n}{tag}_end" pos="0 0 {-re:.17g}"/>',
                "      </body>",
            ]
        lines.append("    </body>")
    lines += [
        f'    <body name="platform" pos="{_fmt(lay.p_build)}">',
        '      <freejoint name="platform"/>',
        f'      <inertial pos="0 0 0" mass="{m_plat:.17g}" diaginertia="{_fmt([i_plat] * 3)}"/>',
        f'      <geom type="cylinder" size="{robot.platform_radius:.6g} {0.5 * thick:.6g}"/>',
    ]
    for i in range(3):
        for side, tag in enumerate("ab"):
            pos = _fmt(lay.platform_site[i][side])
            lines.append(f'      <site name="platform{i + 1}{tag}" pos="{pos}"/>')
    lines += ["    </body>", "  </worldbody>", "  <equality>"]
    for i in range(3):
        for tag in "ab":
            lines.append(f'    <connect site1="rod{i + 1}{tag}_end" site2="platform{i + 1}{tag}"/>')
    lines += ["  </equality>", "</mujoco>", ""]
    return "\n".join(lines)
