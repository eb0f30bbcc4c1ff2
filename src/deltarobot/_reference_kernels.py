"""Compiled joint references: a platform path to joint angles, rates and accelerations,
with the workspace and singularity checks, in one pass over the points (see
:func:`reference_batch`)."""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit_kernel, njit_parallel, prange
from ._kinematics_kernels import COS_PHI, OK, SIN_PHI, centre_row, conditioning, ik_leg_trig

#: ``reference_batch`` statuses of a point that IK reaches (unreachable: the leg, 1-3)
CLOSE_TO_INVERSE, CLOSE_TO_DIRECT, NOT_INVERTIBLE = -1, -2, -3


@njit_kernel
def _det3(a):
    return (
        a[0, 0] * (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1])
        - a[0, 1] * (a[1, 0] * a[2, 2] - a[1, 2] * a[2, 0])
        + a[0, 2] * (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0])
    )


@njit_kernel
def _reference_point(geom, p, v, a, tol, q, dq, ddq, c, u, w, jp):
    """One point of :func:`reference_batch` into ``q``, ``dq``, ``ddq`` (3,); returns its
    status. ``c``, ``u``, ``w``, ``jp`` (3, 3) are work arrays."""
    for i in range(3):
        # the point in leg i's frame (rotation by -phi_i), as ik_point
        xl = COS_PHI[i] * p[0] + SIN_PHI[i] * p[1]
        yl = -SIN_PHI[i] * p[0] + COS_PHI[i] * p[1]
        q[i], ct, st = ik_leg_trig(geom[0], geom[1], geom[2], geom[3], xl, yl, p[2])
        if math.isnan(q[i]):
            return 1 + i
        centre_row(geom, i, ct, st, c, u, w)
    re = geom[3]
    inverse = math.inf
    for i in range(3):
        for k in range(3):
            jp[i, k] = (p[k] - c[i, k]) / re
        inverse = min(inverse, abs(jp[i, 0] * u[i, 0] + jp[i, 1] * u[i, 1] + jp[i, 2] * u[i, 2]))
    if inverse / geom[2] < tol:
        return CLOSE_TO_INVERSE
    if 2.0 * abs(_det3(jp)) / 3.0 < tol and conditioning(jp)[1] < tol:
        return CLOSE_TO_DIRECT
    if inverse == 0.0:
        return NOT_INVERTIBLE
    for i in range(3):
        # b_i = A_i / re, B_ii / re = b_i · u_i; leg i closes |p - c_i| = re, so
        # b_i · (ṗ - u_i θ̇_i) = 0 and, once more in time, the rate and acceleration:
        b0, b1, b2 = jp[i, 0], jp[i, 1], jp[i, 2]
        bu = b0 * u[i, 0] + b1 * u[i, 1] + b2 * u[i, 2]
        dq[i] = (b0 * v[0] + b1 * v[1] + b2 * v[2]) / bu
        r0 = v[0] - u[i, 0] * dq[i]
        r1 = v[1] - u[i, 1] * dq[i]
        r2 = v[2] - u[i, 2] * dq[i]
        bw = b0 * w[i, 0] + b1 * w[i, 1] + b2 * w[i, 2]
        ba = b0 * a[0] + b1 * a[1] + b2 * a[2]
        ddq[i] = ((r0 * r0 + r1 * r1 + r2 * r2) / re + ba - bw * dq[i] * dq[i]) / bu
    return OK


@njit_parallel
def reference_batch(geom, p, v, a, singularity_tol, q_out, dq_out, ddq_out, status_out):
    """Joint reference of a platform path, one pass per point (in parallel): ``q = IK(p)``,
    the rates and accelerations of each leg's closure ``|p - c_i(θ_i)| = re``,

        ``θ̇_i = b_i · ṗ / (b_i · u_i)``,
        ``θ̈_i = (|ṗ - u_i θ̇_i|² / re + b_i · p̈ - b_i · w_i θ̇_i²) / (b_i · u_i)``,

    (``b_i`` the unit forearm vector, ``u_i``, ``w_i`` the first and second derivatives
    of the sphere centre ``c_i`` in ``θ_i``: the same as ``J⁻¹ ṗ`` and
    ``J⁻¹ (p̈ - J̇ θ̇)``, leg by leg), and the singularity checks.

    Parameters
    ----------
    geom : (4,) [m]; p, v, a : (N, 3) platform position [m], velocity [m/s] and
    acceleration [m/s²]; singularity_tol : threshold on the two measures of
    ``kinematics.singularity_measures`` (``inverse`` = min_i |b_i · u_i| / rf, ``direct``
    = the smallest singular value of the unit-row ``J_p``); q_out, dq_out, ddq_out : (N, 3)
    out [rad], [rad/s], [rad/s²]; status_out : (N,) out: 0, the leg (1-3) that cannot
    reach the point, ``CLOSE_TO_INVERSE``, ``CLOSE_TO_DIRECT`` (a measure below the
    threshold) or ``NOT_INVERTIBLE``. The direct measure is computed only where its
    lower bound ``2 |det J_p| / 3`` (``λ_min ≥ 4 det S / tr(S)²`` for ``S = J_pᵀ J_p``,
    ``tr S = 3``) does not clear the threshold.
    """
    n_points = p.shape[0]
    n_chunks = min(n_points, 64)
    for chunk in prange(n_chunks):  # work arrays per chunk, not per point
        c = np.empty((3, 3))
        u = np.empty((3, 3))
        w = np.empty((3, 3))
        jp = np.empty((3, 3))
        q = np.zeros(3)
        dq = np.zeros(3)
        ddq = np.zeros(3)
        for n in range(chunk * n_points // n_chunks, (chunk + 1) * n_points // n_chunks):
            status_out[n] = _reference_point(
                geom, p[n], v[n], a[n], singularity_tol, q, dq, ddq, c, u, w, jp
            )
            for i in range(3):
                q_out[n, i] = q[i]
                dq_out[n, i] = dq[i]
                ddq_out[n, i] = ddq[i]
