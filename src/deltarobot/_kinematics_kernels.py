"""Scalar kinematics kernels over the three legs, compiled with numba.

One implementation serves the vectorised public API (:mod:`deltarobot.kinematics`)
and the simulation loop. Kernels take the geometry vector ``geom = [R, r, rf, re]``
[m] (see :meth:`DeltaRobot.geometry`), write into caller-owned arrays and return an
integer status instead of raising, so that the hot loop never allocates.

Leg ``i`` is leg 1 turned by ``PHI[i]`` about z. In leg 1's frame the actuated joint
is at ``(0, -R, 0)``, the elbow at ``(0, -R - rf cos θ, -rf sin θ)`` and the forearm
meets the platform at ``p + (0, -r, 0)``. Each forearm closes the loop
``|p - c_i| = re`` with the sphere centre ``c_i = elbow_i - platform offset_i``.
Differentiating gives ``A ṗ = B θ̇`` with rows ``A_i = (p - c_i)^T`` and
``B_ii = (p - c_i) · u_i``, ``u_i = ∂c_i/∂θ_i``: the thesis's ``J_p`` and ``J_θ``
(eq. 3.48, 3.53) up to the factor ``re``.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit, njit_kernel

COS_PHI = np.array([1.0, -0.5, -0.5])
SIN_PHI = np.array([0.0, math.sqrt(3.0) / 2.0, -math.sqrt(3.0) / 2.0])

OK = 0
UNREACHABLE = 1
DIRECT_SINGULAR = 2
INVERSE_SINGULAR = 3
DEGENERATE = 4


@njit_kernel
def ik_leg(big_r, r, rf, re, x, y, z):
    """Joint angle [rad] of leg 1 for the platform at local ``(x, y, z)``; NaN if unreachable."""
    return ik_leg_trig(big_r, r, rf, re, x, y, z)[0]


@njit_kernel
def ik_leg_trig(big_r, r, rf, re, x, y, z):
    """``(θ, cos θ, sin θ)`` of :func:`ik_leg`, the cosine and sine from the closed form
    itself (no further transcendental call); NaNs if unreachable."""
    dy = y - r + big_r  # from the joint to the platform attachment, in the leg plane
    dz = z
    rho2 = re * re - x * x  # squared radius of the forearm sphere cut by the leg plane
    d2 = dy * dy + dz * dz
    if rho2 <= 0.0 or d2 == 0.0:
        return math.nan, math.nan, math.nan
    d = math.sqrt(d2)
    c = -(rf * rf + d2 - rho2) / (2.0 * rf * d)
    if c < -1.0 or c > 1.0:
        return math.nan, math.nan, math.nan
    # elbow-out branch: the elbow lies on the outer side of the joint-attachment line
    theta = math.atan2(dz, dy) + math.acos(c)
    if theta > math.pi:
        theta -= 2.0 * math.pi
    # θ = α + β with (cos α, sin α) = (dy, dz) / d and (cos β, sin β) = (c, √(1 - c²))
    sb = math.sqrt(1.0 - c * c)
    return theta, (dy * c - dz * sb) / d, (dz * c + dy * sb) / d


@njit_kernel
def ik_point(geom, x, y, z, theta_out):
    """Inverse kinematics of one point; returns 0 or ``1 + leg`` of the first leg that fails."""
    status = OK
    for i in range(3):
        # turn the point into leg i's frame (rotation by -phi_i)
        xl = COS_PHI[i] * x + SIN_PHI[i] * y
        yl = -SIN_PHI[i] * x + COS_PHI[i] * y
        t = ik_leg(geom[0], geom[1], geom[2], geom[3], xl, yl, z)
        theta_out[i] = t
        if math.isnan(t) and status == OK:
            status = 1 + i
    return status


@njit_kernel
def sphere_centres(geom, theta, c_out, u_out, w_out):
    """Sphere centres ``c_i`` [m] and their first and second derivatives in ``θ_i``.

    Rows of ``c_out``, ``u_out = ∂c_i/∂θ_i`` [m/rad] and ``w_out = ∂²c_i/∂θ_i²``, (3, 3).
    """
    for i in range(3):
        centre_row(geom, i, math.cos(theta[i]), math.sin(theta[i]), c_out, u_out, w_out)


@njit_kernel
def centre_row(geom, i, ct, st, c_out, u_out, w_out):
    """Row ``i`` of :func:`sphere_centres` from ``cos θ_i``, ``sin θ_i``."""
    big_r, r, rf = geom[0], geom[1], geom[2]
    yl = -(big_r - r) - rf * ct
    zl = -rf * st
    c_out[i, 0] = -SIN_PHI[i] * yl
    c_out[i, 1] = COS_PHI[i] * yl
    c_out[i, 2] = zl
    u_out[i, 0] = -SIN_PHI[i] * rf * st
    u_out[i, 1] = COS_PHI[i] * rf * st
    u_out[i, 2] = -rf * ct
    w_out[i, 0] = -SIN_PHI[i] * rf * ct
    w_out[i, 1] = COS_PHI[i] * rf * ct
    w_out[i, 2] = rf * st


@njit_kernel
def elbows(geom, theta, out):
    """Elbow positions [m], rows of ``out`` (3, 3)."""
    big_r, rf = geom[0], geom[2]
    for i in range(3):
        yl = -big_r - rf * math.cos(theta[i])
        out[i, 0] = -SIN_PHI[i] * yl
        out[i, 1] = COS_PHI[i] * yl
        out[i, 2] = -rf * math.sin(theta[i])


@njit_kernel
def fk_from_centres(re, c, p_out):
    """Lower intersection of three spheres of radius ``re`` centred at the rows of ``c``."""
    ax = c[0, 0] - c[2, 0]
    ay = c[0, 1] - c[2, 1]
    az = c[0, 2] - c[2, 2]
    bx = c[1, 0] - c[2, 0]
    by = c[1, 1] - c[2, 1]
    bz = c[1, 2] - c[2, 2]
    nx = ay * bz - az * by
    ny = az * bx - ax * bz
    nz = ax * by - ay * bx
    n2 = nx * nx + ny * ny + nz * nz
    a2 = ax * ax + ay * ay + az * az
    b2 = bx * bx + by * by + bz * bz
    scale = max(a2, b2)
    if n2 <= 1e-24 * scale * scale:
        return DEGENERATE
    # circumcentre: c3 + ((|a|^2 b - |b|^2 a) x n) / (2 |n|^2)
    vx = a2 * bx - b2 * ax
    vy = a2 * by - b2 * ay
    vz = a2 * bz - b2 * az
    ox = (vy * nz - vz * ny) / (2.0 * n2)
    oy = (vz * nx - vx * nz) / (2.0 * n2)
    oz = (vx * ny - vy * nx) / (2.0 * n2)
    h2 = re * re - (ox * ox + oy * oy + oz * oz)
    if h2 < 0.0:
        return UNREACHABLE
    s = math.sqrt(h2 / n2)
    if nz > 0.0:
        s = -s  # the platform is the solution below the centres' plane
    p_out[0] = c[2, 0] + ox + s * nx
    p_out[1] = c[2, 1] + oy + s * ny
    p_out[2] = c[2, 2] + oz + s * nz
    return OK


@njit_kernel
def inv3(a, out):
    """Inverse of a 3x3 matrix by cofactors; returns the determinant (0 when singular)."""
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    if det == 0.0:
        return 0.0
    inv = 1.0 / det
    out[0, 0] = c00 * inv
    out[1, 0] = c01 * inv
    out[2, 0] = c02 * inv
    out[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) * inv
    out[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) * inv
    out[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) * inv
    out[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) * inv
    out[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) * inv
    out[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) * inv
    return det


# rows of the (N_WORK, 3, 3) work array used by ``kinematic_state``
W_C, W_U, W_W, W_A, W_AINV, W_T = 0, 1, 2, 3, 4, 5
N_WORK = 6


@njit_kernel
def kinematic_state(geom, theta, dtheta, work, p, jac, jac_dot, sing_tol):
    """Platform position, Jacobian and its time derivative at ``(θ, θ̇)``.

    Parameters
    ----------
    geom : (4,) geometry [m]; theta, dtheta : (3,) [rad], [rad/s];
    work : (N_WORK, 3, 3) scratch, rows ``W_C`` (centres), ``W_U``, ``W_W`` hold
        ``c_i``, ``∂c_i/∂θ_i``, ``∂²c_i/∂θ_i²`` on return;
    p : (3,) out [m]; jac, jac_dot : (3, 3) out, ``ṗ = J θ̇`` [m/rad], ``J̇`` [m/rad/s];
    sing_tol : float, relative threshold on |det A| / re^3 for a direct singularity.

    Returns
    -------
    int : OK, UNREACHABLE, DEGENERATE or DIRECT_SINGULAR.
    """
    status = position_jacobian(geom, theta, work, p, jac, sing_tol)
    if status != OK:
        return status
    jacobian_rate(work, jac, dtheta, jac_dot)
    return OK


@njit_kernel
def position_jacobian(geom, theta, work, p, jac, sing_tol):
    """The position ``p`` and Jacobian ``J`` of :func:`kinematic_state`, leaving in ``work``
    what :func:`jacobian_rate` needs; returns the same status."""
    c = work[W_C]
    u = work[W_U]
    w = work[W_W]
    a = work[W_A]
    ainv = work[W_AINV]
    re = geom[3]
    sphere_centres(geom, theta, c, u, w)
    status = fk_from_centres(re, c, p)
    if status != OK:
        return status
    for i in range(3):
        for k in range(3):
            a[i, k] = p[k] - c[i, k]
    det = inv3(a, ainv)
    if abs(det) <= sing_tol * re * re * re:
        return DIRECT_SINGULAR
    # B_ii and J = A^-1 B
    for i in range(3):
        # B_ii = 0 (inverse singularity) leaves J finite with a zero column: no error here
        bii = a[i, 0] * u[i, 0] + a[i, 1] * u[i, 1] + a[i, 2] * u[i, 2]
        for k in range(3):
            jac[k, i] = ainv[k, i] * bii
    return OK


@njit_kernel
def jacobian_rate(work, jac, dtheta, jac_dot):
    """``J̇`` along ``θ̇`` from the ``work`` and ``J`` of :func:`position_jacobian`."""
    u = work[W_U]
    w = work[W_W]
    a = work[W_A]
    ainv = work[W_AINV]
    tmp = work[W_T]
    # ṗ = J θ̇
    pd0 = jac[0, 0] * dtheta[0] + jac[0, 1] * dtheta[1] + jac[0, 2] * dtheta[2]
    pd1 = jac[1, 0] * dtheta[0] + jac[1, 1] * dtheta[1] + jac[1, 2] * dtheta[2]
    pd2 = jac[2, 0] * dtheta[0] + jac[2, 1] * dtheta[1] + jac[2, 2] * dtheta[2]
    # J̇ = A^-1 (Ḃ - Ȧ J), Ȧ_i = (ṗ - u_i θ̇_i)^T, Ḃ_ii = Ȧ_i · u_i + A_i · w_i θ̇_i
    for i in range(3):
        r0 = pd0 - u[i, 0] * dtheta[i]
        r1 = pd1 - u[i, 1] * dtheta[i]
        r2 = pd2 - u[i, 2] * dtheta[i]
        bdot = r0 * u[i, 0] + r1 * u[i, 1] + r2 * u[i, 2]
        bdot += (a[i, 0] * w[i, 0] + a[i, 1] * w[i, 1] + a[i, 2] * w[i, 2]) * dtheta[i]
        for k in range(3):
            tmp[i, k] = -(r0 * jac[0, k] + r1 * jac[1, k] + r2 * jac[2, k])
        tmp[i, i] += bdot
    for m in range(3):
        for k in range(3):
            jac_dot[m, k] = ainv[m, 0] * tmp[0, k] + ainv[m, 1] * tmp[1, k] + ainv[m, 2] * tmp[2, k]


# --- batch loops behind the vectorised API -------------------------------------------


@njit
def ik_batch(geom, points, theta_out, status_out):
    """Inverse kinematics of ``points`` (N, 3) into ``theta_out`` (N, 3) and ``status_out`` (N,)."""
    for n in range(points.shape[0]):
        status_out[n] = ik_point(geom, points[n, 0], points[n, 1], points[n, 2], theta_out[n])


@njit
def fk_batch(geom, theta, p_out, status_out):
    """Forward kinematics of ``theta`` (N, 3) into ``p_out`` (N, 3) and ``status_out`` (N,)."""
    c = np.empty((3, 3))
    u = np.empty((3, 3))
    w = np.empty((3, 3))
    for n in range(theta.shape[0]):
        sphere_centres(geom, theta[n], c, u, w)
        status_out[n] = fk_from_centres(geom[3], c, p_out[n])


@njit
def jacobian_batch(geom, theta, dtheta, p_out, jac_out, jac_dot_out, status_out, sing_tol):
    """``kinematic_state`` over a batch: theta, dtheta (N, 3) -> p (N, 3), J, J̇ (N, 3, 3)."""
    work = np.empty((N_WORK, 3, 3))
    for n in range(theta.shape[0]):
        status_out[n] = kinematic_state(
            geom, theta[n], dtheta[n], work, p_out[n], jac_out[n], jac_dot_out[n], sing_tol
        )


@njit
def thesis_jacobians_batch(geom, theta, jp_out, jt_out, status_out):
    """Thesis ``J_p`` (rows: unit forearm directions) and diagonal ``J_θ`` [m], (N, 3, 3).

    ``J_p ṗ = J_θ θ̇`` (eq. 3.51). Status as for ``kinematic_state`` (no singularity test).
    """
    c = np.empty((3, 3))
    u = np.empty((3, 3))
    w = np.empty((3, 3))
    p = np.empty(3)
    re = geom[3]
    for n in range(theta.shape[0]):
        sphere_centres(geom, theta[n], c, u, w)
        status_out[n] = fk_from_centres(re, c, p)
        for i in range(3):
            for k in range(3):
                jp_out[n, i, k] = (p[k] - c[i, k]) / re
                jt_out[n, i, k] = 0.0
            jt_out[n, i, i] = (
                jp_out[n, i, 0] * u[i, 0] + jp_out[n, i, 1] * u[i, 1] + jp_out[n, i, 2] * u[i, 2]
            )


@njit_kernel
def conditioning(jac):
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
