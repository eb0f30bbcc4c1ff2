"""Compiled point kernels: reachability and conditioning of Cartesian points and of
joint samples, with the status codes they return."""

from __future__ import annotations

import math

import numpy as np

from .. import _kinematics_kernels as K
from .._jit import njit

# status codes of the point kernels
REACHABLE = 0
OUT_OF_REACH = 1  #: some leg cannot close its loop
JOINT_LIMIT = 2  #: an angle is outside [theta_min, theta_max]
OTHER_MODE = 3  #: not the elbow-out / platform-below assembly mode


@njit
def _conditioning(jac):
    """``(κ, σ_min)`` of a 3x3 matrix from the eigenvalues of ``JᵀJ`` (closed form).

    σ_min is taken as ``|det J| / (σ_1 σ_2)``, which keeps its relative accuracy far
    closer to a singularity than the smallest eigenvalue itself would.
    """
    m00 = jac[0, 0] * jac[0, 0] + jac[1, 0] * jac[1, 0] + jac[2, 0] * jac[2, 0]
    m11 = jac[0, 1] * jac[0, 1] + jac[1, 1] * jac[1, 1] + jac[2, 1] * jac[2, 1]
    m22 = jac[0, 2] * jac[0, 2] + jac[1, 2] * jac[1, 2] + jac[2, 2] * jac[2, 2]
    m01 = jac[0, 0] * jac[0, 1] + jac[1, 0] * jac[1, 1] + jac[2, 0] * jac[2, 1]
    m02 = jac[0, 0] * jac[0, 2] + jac[1, 0] * jac[1, 2] + jac[2, 0] * jac[2, 2]
    m12 = jac[0, 1] * jac[0, 2] + jac[1, 1] * jac[1, 2] + jac[2, 1] * jac[2, 2]
    det = (
        jac[0, 0] * (jac[1, 1] * jac[2, 2] - jac[1, 2] * jac[2, 1])
        - jac[0, 1] * (jac[1, 0] * jac[2, 2] - jac[1, 2] * jac[2, 0])
        + jac[0, 2] * (jac[1, 0] * jac[2, 1] - jac[1, 1] * jac[2, 0])
    )
    q = (m00 + m11 + m22) / 3.0
    off = m01 * m01 + m02 * m02 + m12 * m12
    p2 = (m00 - q) ** 2 + (m11 - q) ** 2 + (m22 - q) ** 2 + 2.0 * off
    if p2 <= 1e-30 * q * q:
        if q <= 0.0:
            return math.inf, 0.0
        return 1.0, math.sqrt(q)  # isotropic
    p = math.sqrt(p2 / 6.0)
    b00 = (m00 - q) / p
    b11 = (m11 - q) / p
    b22 = (m22 - q) / p
    b01 = m01 / p
    b02 = m02 / p
    b12 = m12 / p
    r = 0.5 * (
        b00 * (b11 * b22 - b12 * b12)
        - b01 * (b01 * b22 - b12 * b02)
        + b02 * (b01 * b12 - b11 * b02)
    )
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    lam1 = q + 2.0 * p * math.cos(phi)
    lam3 = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    lam2 = 3.0 * q - lam1 - lam3
    if lam2 < lam3:
        lam2 = lam3
    if det == 0.0 or lam1 <= 0.0 or lam2 <= 0.0:
        return math.inf, 0.0
    s1 = math.sqrt(lam1)
    s_min = abs(det) / (s1 * math.sqrt(lam2))
    return s1 / s_min, s_min


@njit
def _measure_points(geom, lo, hi, points, theta_out, cond_out, sigma_out, status_out):
    """Reachability and conditioning of Cartesian ``points`` (N, 3); NaN where unreachable."""
    work = np.empty((K.N_WORK, 3, 3))
    p = np.empty(3)
    jac = np.empty((3, 3))
    jdot = np.empty((3, 3))
    zero = np.zeros(3)
    tol = 1e-9 * (geom[2] + geom[3])
    for n in range(points.shape[0]):
        th = theta_out[n]
        cond_out[n] = math.nan
        sigma_out[n] = math.nan
        if K.ik_point(geom, points[n, 0], points[n, 1], points[n, 2], th) != K.OK:
            status_out[n] = OUT_OF_REACH
            continue
        if th[0] < lo or th[0] > hi or th[1] < lo or th[1] > hi or th[2] < lo or th[2] > hi:
            status_out[n] = JOINT_LIMIT
            continue
        st = K.kinematic_state(geom, th, zero, work, p, jac, jdot, 0.0)
        if st != K.OK and st != K.DIRECT_SINGULAR:
            status_out[n] = OTHER_MODE
            continue
        err = abs(p[0] - points[n, 0]) + abs(p[1] - points[n, 1]) + abs(p[2] - points[n, 2])
        if err > tol:
            status_out[n] = OTHER_MODE
            continue
        status_out[n] = REACHABLE
        if st == K.DIRECT_SINGULAR:
            cond_out[n] = math.inf
            sigma_out[n] = 0.0
        else:
            cond_out[n], sigma_out[n] = _conditioning(jac)


@njit
def _measure_joints(geom, theta, p_out, cond_out, status_out):
    """Forward kinematics and conditioning of joint samples ``theta`` (N, 3).

    ``status_out`` is REACHABLE for elbow-out poses (``(p - c_i)·∂c_i/∂θ_i > 0`` for
    every leg, the branch inverse kinematics returns), else OTHER_MODE or OUT_OF_REACH.
    """
    work = np.empty((K.N_WORK, 3, 3))
    jac = np.empty((3, 3))
    jdot = np.empty((3, 3))
    zero = np.zeros(3)
    for n in range(theta.shape[0]):
        cond_out[n] = math.nan
        st = K.kinematic_state(geom, theta[n], zero, work, p_out[n], jac, jdot, 0.0)
        if st != K.OK and st != K.DIRECT_SINGULAR:
            status_out[n] = OUT_OF_REACH
            continue
        c = work[K.W_C]
        u = work[K.W_U]
        status_out[n] = REACHABLE
        for i in range(3):
            b = 0.0
            for k in range(3):
                b += (p_out[n, k] - c[i, k]) * u[i, k]
            if b <= 0.0:
                status_out[n] = OTHER_MODE
        if status_out[n] == REACHABLE:
            if st == K.DIRECT_SINGULAR:
                cond_out[n] = math.inf
            else:
                cond_out[n] = _conditioning(jac)[0]
