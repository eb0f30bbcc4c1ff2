"""Exact Lagrangian model of the idealised Delta robot."""

from __future__ import annotations

from ..robot import DeltaRobot
from .base import AnalyticModel, FloatArray, model_coefficients


def rigid_coefficients(robot: DeltaRobot) -> FloatArray:
    """Kernel coefficients of uniform slender forearm rods.

    Each upper arm is a uniform rod (m_arm rf²/3 about its joint) plus motor inertia;
    each of the six forearm rods has ``T = m_rod/6 (v_a² + v_a·v_b + v_b²)`` from its
    end velocities; the platform is a translating point mass.
    """
    return model_coefficients(
        robot,
        k_aa=2.0 * robot.m_rod / 3.0,
        k_ab=robot.m_rod / 3.0,
        k_bb=2.0 * robot.m_rod + robot.m_platform,
    )


class RigidModel(AnalyticModel):
    """Rigid-body model: arms as uniform rods, forearm rods as uniform slender rods,
    the platform a point mass; exact for this idealisation."""

    @staticmethod
    def _coefficients(robot: DeltaRobot) -> FloatArray:
        return rigid_coefficients(robot)
