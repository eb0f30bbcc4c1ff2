"""The gate in joint space, and the drive's torque along it as a function of the path speed.

Along a path ``q(s)`` with the path speed ``ṡ`` and acceleration ``s̈``:
``q̇ = q_s ṡ`` and ``q̈ = q_s s̈ + q_ss ṡ²``, so the rigid model's torque
``τ = M q̈ + C(q, q̇) q̇ + G`` (C quadratic in q̇) and the motor torque referred to the link
(:mod:`.limits`) are

    τ_m' = a(s) s̈ + b(s) ṡ² + c(s) + d(s) ṡ

with ``a = (M q_s)/η + N² J_m q_s``, ``b = (M q_ss + C(q, q_s) q_s)/η + N² J_m q_ss``,
``c = G/η + N F_c sign(q_s)`` and the viscous part ``d = (c_d/η + N² b_m) q_s`` (the
robot's joint damping ``c_d`` and the motor's). TOPP-RA takes constraints linear in
``(s̈, ṡ²)``; the small viscous part is kept out of them and the torque limit lowered
by its largest value at the speed limit instead (:func:`planning_limit`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..dynamics import RigidModel
from ..errors import SingularityError, UnreachableError
from ..references import joint_reference
from ..robot import DeltaRobot
from ..workspace import DEFAULT_CONDITION_MAX, condition_map
from .gate import Gate
from .limits import DriveLimits

FloatArray = NDArray[np.float64]


def with_payload(robot: DeltaRobot, payload: float) -> DeltaRobot:
    """``robot`` carrying ``payload`` [kg] (>= 0) on its platform."""
    from .._validate import nonnegative

    kg = nonnegative(payload, "payload", unit="kg")
    return robot.replace(m_platform=robot.m_platform + kg)


@dataclass(frozen=True)
class PathCoefficients:
    """The joint path and the torque coefficients at path points ``s`` (N,) [m].

    ``p`` (N, 3) [m]; ``q`` [rad], ``qs`` [rad/m], ``qss`` [rad/m²]; ``a`` [N m s²/m],
    ``b`` [N m s²/m²], ``c`` [N m], ``d`` [N m s/m], each (N, 3) (module docs).
    """

    s: FloatArray
    p: FloatArray
    q: FloatArray
    qs: FloatArray
    qss: FloatArray
    a: FloatArray
    b: FloatArray
    c: FloatArray
    d: FloatArray

    def motor_torque(self, sd: ArrayLike, sdd: ArrayLike) -> FloatArray:
        """``τ_m'`` [N m] (N, 3) at the path speeds ``sd`` [m/s] and accelerations ``sdd``."""
        sd_ = np.asarray(sd, dtype=float)[:, None]
        sdd_ = np.asarray(sdd, dtype=float)[:, None]
        return self.a * sdd_ + self.b * sd_**2 + self.c + self.d * sd_


class JointPath:
    """The gate ``gate`` in the joint space of ``robot`` (payload included), checked
    against the usable workspace, with the torque coefficients of ``limits``.

    Raises
    ------
    UnreachableError
        A point of the gate is outside the workspace, beyond a joint limit, or outside
        the usable set (condition number of ``J`` above ``condition_max``).
    SingularityError
        A point is closer to a singularity than the references' tolerance.
    """

    def __init__(
        self,
        robot: DeltaRobot,
        gate: Gate,
        limits: DriveLimits,
        *,
        condition_max: float = DEFAULT_CONDITION_MAX,
        check_points: int = 401,
    ) -> None:
        self.robot, self.gate, self.limits = robot, gate, limits
        self.length = gate.length
        self._model = RigidModel(robot.replace(damping=0.0))
        s = np.linspace(0.0, self.length, check_points)
        p = gate.evaluate(s)[0]
        try:  # reachability, joint limits, singularities
            joint_reference(robot, gate, s)
        except (UnreachableError, SingularityError) as exc:
            raise type(exc)(
                f"the gate from {np.round(gate.start, 4).tolist()} to "
                f"{np.round(gate.end, 4).tolist()} m cannot be followed: {exc} (t is here the "
                "path coordinate s [m])"
            ) from None
        _, cond = condition_map(robot, p)
        bad = ~(cond <= condition_max)
        if np.any(bad):
            k = int(np.argmax(bad))
            raise UnreachableError(
                f"the gate leaves the usable workspace of {robot.name!r}: at "
                f"{np.round(p[k], 4).tolist()} m the condition number of J is {cond[k]:.3g}, "
                f"above condition_max = {condition_max:g} ({int(bad.sum())} of {bad.size} "
                "points); move the gate (center, heading) or make it smaller"
            )

    def coefficients(self, s: ArrayLike) -> PathCoefficients:
        """:class:`PathCoefficients` at ``s`` (N,) [m] within ``[0, length]``."""
        ss = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        ref = joint_reference(self.robot, self.gate, ss, singularity_tol=0.0)
        q, qs, qss = np.array(ref.q), np.array(ref.dq), np.array(ref.ddq)
        m, cmat, g = self._model.terms(q, qs)
        lim, eta = self.limits, self.limits.efficiency
        mq = np.einsum("nij,nj->ni", m, qs)
        b_rigid = np.einsum("nij,nj->ni", m, qss) + np.einsum("nij,nj->ni", cmat, qs)
        a = mq / eta + lim.reflected_inertia * qs
        b = b_rigid / eta + lim.reflected_inertia * qss
        c = g / eta + lim.coulomb * np.sign(qs)
        d = (self.robot.damping / eta + lim.viscous) * qs
        return PathCoefficients(ss, np.array(ref.p), q, qs, qss, a, b, c, d)

    def planning_limit(self) -> float:
        """The limit on ``|a s̈ + b ṡ² + c|`` [N m]: ``N k_t i_peak`` less the largest
        viscous torque at the speed limit (module docs)."""
        lim = self.limits
        viscous = (self.robot.damping / lim.efficiency + lim.viscous) * lim.speed_limit
        return lim.motor_torque_limit - viscous


def link_torque(robot: DeltaRobot, q: FloatArray, dq: FloatArray, ddq: FloatArray) -> FloatArray:
    """The rigid model's inverse dynamics ``τ = M q̈ + C q̇ + G`` [N m] (N, 3), damping
    included, of ``robot`` (payload included) at ``(q, q̇, q̈)``."""
    return RigidModel(robot).inverse_dynamics(q, dq, ddq)


def motor_torque(
    robot: DeltaRobot, limits: DriveLimits, q: FloatArray, dq: FloatArray, ddq: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """``(τ, τ_motor)``: the link torque [N m] and the motor shaft torque
    ``(τ/η + N² J_m q̈ + N F_c sign q̇ + N² b_m q̇) / N`` [N m], each (N, 3)."""
    tau = link_torque(robot, q, dq, ddq)
    lim = limits
    ref = tau / lim.efficiency + lim.reflected_inertia * ddq
    ref = ref + lim.coulomb * np.sign(dq) + lim.viscous * dq
    return tau, ref / lim.ratio
