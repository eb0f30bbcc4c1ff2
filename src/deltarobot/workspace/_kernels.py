"""Compiled point kernels: reachability and conditioning of Cartesian points and of
joint samples, with the status codes they return."""

from __future__ import annotations

import math

import numpy as np

from .. import _kinematics_kernels as K
from .._jit import njit
from .._kinematics_kernels import conditioning as _conditioning

# status codes of the point kernels
REACHABLE = 0
OUT_OF_REACH = 1  #: some leg cannot close its loop
JOINT_LIMIT = 2  #: an angle is outside [theta_min, theta_max]
OTHER_MODE = 3  #: not the elbow-out / platform-below assembly mode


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
