"""The thesis's simplified Newton-Euler model (§3.6.1, eq. 3.59-3.68)."""

from __future__ import annotations

from ..robot import DeltaRobot
from .base import AnalyticModel, FloatArray, model_coefficients


def lumped_coefficients(robot: DeltaRobot) -> FloatArray:
    """Kernel coefficients: each rod's mass split in halves at its two ends.

    ``I_A = motor_inertia + m_arm rf²/3 + m_rod rf² (+ m_elbow rf²)`` at each joint and
    ``m = 3 m_rod + m_platform`` translating with the platform (eq. 3.60, 3.61).
    """
    return model_coefficients(robot, k_aa=robot.m_rod, k_ab=0.0, k_bb=robot.moving_mass)


class LumpedModel(AnalyticModel):
    """Configuration-dependent lumped model: ``M = I_A 1 + m Jᵀ J``, ``C = c_d 1 + m Jᵀ J̇``,
    ``G = -g rf (m_arm/2 + m_rod) cos θ + m g Jᵀ e_z``.

    (The thesis writes ``(Jᵀ)⁻¹`` for its Jacobian ``θ̇ = J_thesis ṗ``; ours maps
    ``ṗ = J θ̇``, so its inverse is our ``J``.)
    """

    @staticmethod
    def _coefficients(robot: DeltaRobot) -> FloatArray:
        return lumped_coefficients(robot)
