"""Exact Lagrangian model of the idealised Delta robot."""

from __future__ import annotations

import numpy as np

from ..robot import DeltaRobot
from . import _kernels as K
from .base import AnalyticModel, FloatArray


def rigid_coefficients(robot: DeltaRobot) -> FloatArray:
    """Kernel coefficients of uniform slender forearm rods.

    Each upper arm is a uniform rod (m_arm rf²/3 about its joint) plus motor inertia;
    each of the six forearm rods has ``T = m_rod/6 (v_a² + v_a·v_b + v_b²)`` from its
    end velocities; the platform is a translating point mass.
    """
    params = np.zeros(K.N_PARAMS)
    params[K.P_I_JOINT] = robot.motor_inertia + (robot.m_arm / 3.0 + robot.m_elbow) * robot.rf**2
    params[K.P_K_AA] = 2.0 * robot.m_rod / 3.0
    params[K.P_K_AB] = robot.m_rod / 3.0
    params[K.P_K_BB] = 2.0 * robot.m_rod + robot.m_platform
    params[K.P_MG_ELBOW] = 0.5 * robot.m_arm + robot.m_rod + robot.m_elbow
    params[K.P_MG_PLATFORM] = robot.moving_mass
    params[K.P_DAMPING] = robot.damping
    params[K.P_G] = robot.gravity
    return params


class RigidModel(AnalyticModel):
    """Rigid-body model: arms as uniform rods, forearm rods as uniform slender rods,
    the platform a point mass; exact for this idealisation."""

    @staticmethod
    def _coefficients(robot: DeltaRobot) -> FloatArray:
        return rigid_coefficients(robot)
