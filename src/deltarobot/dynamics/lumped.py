"""The thesis's simplified Newton-Euler model (§3.6.1, eq. 3.59-3.68)."""

from __future__ import annotations

import numpy as np

from ..robot import DeltaRobot
from . import _kernels as K
from .base import AnalyticModel, FloatArray


def lumped_coefficients(robot: DeltaRobot) -> FloatArray:
    """Kernel coefficients: each rod's mass split in halves at its two ends.

    ``I_A = motor_inertia + m_arm rf²/3 + m_rod rf² (+ m_elbow rf²)`` at each joint and
    ``m = 3 m_rod + m_platform`` translating with the platform (eq. 3.60, 3.61).
    """
    params = np.zeros(K.N_PARAMS)
    params[K.P_I_JOINT] = robot.motor_inertia + (robot.m_arm / 3.0 + robot.m_elbow) * robot.rf**2
    params[K.P_K_AA] = robot.m_rod
    params[K.P_K_AB] = 0.0
    params[K.P_K_BB] = robot.moving_mass
    params[K.P_MG_ELBOW] = 0.5 * robot.m_arm + robot.m_rod + robot.m_elbow
    params[K.P_MG_PLATFORM] = robot.moving_mass
    params[K.P_DAMPING] = robot.damping
    params[K.P_G] = robot.gravity
    return params


class LumpedModel(AnalyticModel):
    """Configuration-dependent lumped model: ``M = I_A 1 + m Jᵀ J``, ``C = c_d 1 + m Jᵀ J̇``,
    ``G = -g rf (m_arm/2 + m_rod) cos θ + m g Jᵀ e_z``.

    (The thesis writes ``(Jᵀ)⁻¹`` for its Jacobian ``θ̇ = J_thesis ṗ``; ours maps
    ``ṗ = J θ̇``, so its inverse is our ``J``.)
    """

    @staticmethod
    def _coefficients(robot: DeltaRobot) -> FloatArray:
        return lumped_coefficients(robot)
