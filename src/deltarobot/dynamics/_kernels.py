"""Compiled dynamics kernel shared by every analytic model.

Both analytic models have kinetic energy that is a constant quadratic form of body
velocities that are linear in θ̇: per leg, the elbow velocity ``v_a = u_i θ̇_i`` and
the platform velocity ``v_b = J θ̇``,

    T = ½ I_joint |θ̇|² + Σ_i ½ [v_a; v_b]^T [[k_aa, k_ab], [k_ab, ·]] [v_a; v_b]
        + ½ k_bb |v_b|²,

so ``M = Σ J_v^T K J_v`` and ``C = Σ J_v^T K J̇_v`` (+ damping), a factorisation for
which ``Ṁ - 2C`` is skew-symmetric. The models differ only in the coefficients:

* lumped (thesis eq. 3.59-3.68): rods split into point masses at their ends,
  ``k_aa = m_rod`` per leg, ``k_ab = 0``, ``k_bb = 3 m_rod + m_platform``;
* rigid (uniform slender rods, T_rod = m/6 (v_a² + v_a·v_b + v_b²)):
  ``k_aa = 2 m_rod/3``, ``k_ab = m_rod/3`` per leg, ``k_bb = 2 m_rod + m_platform``.

Gravity is the same for both: half the arm and one rod's mass at each elbow height,
the platform and three rods' mass at the platform.

:func:`forward_dynamics` and :func:`inverse_dynamics` add the joint friction
(:func:`~deltarobot.dynamics.friction.friction_torque`) and solve for one state, for
compiled callers outside the simulator (the MuJoCo validation); the simulator's loop
uses :func:`terms_from_kinematics` so that the plant and the controller's model share
one kinematics pass, and adds the scenario's friction itself.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit, njit_kernel
from .._kinematics_kernels import N_WORK, OK, W_U, W_W, inv3, kinematic_state
from .._layout import Layout
from .friction import friction_torque

#: the model coefficient vector (``AnalyticModel.params``); table in docs/dynamics.md
MODEL = Layout(
    "model coefficients",
    """
    i_joint     | kg m²     | I_joint, inertia about each actuated joint (motor, arm, elbow)
    k_aa        | kg        | k_aa, mass weight of the elbow velocity v_a, per leg
    k_ab        | kg        | k_ab, cross weight of v_a and the platform velocity v_b, per leg
    k_bb        | kg        | k_bb, mass translating with the platform
    mg_elbow    | kg        | mass whose weight acts at each elbow
    mg_platform | kg        | mass whose weight acts at the platform
    damping     | N m s/rad | c_d, viscous joint damping in C
    g           | m/s²      | gravitational acceleration
    """,
)
P_I_JOINT, P_K_AA, P_K_AB, P_K_BB = MODEL.indices("i_joint", "k_aa", "k_ab", "k_bb")
P_MG_ELBOW, P_MG_PLATFORM, P_DAMPING, P_G = MODEL.indices("mg_elbow", "mg_platform", "damping", "g")
N_PARAMS = MODEL.size


@njit_kernel
def model_terms(geom, params, theta, dtheta, work, p, jac, jdot, m_out, c_out, g_out, sing_tol):
    """Mass matrix, Coriolis matrix (with damping) and gravity torque at ``(θ, θ̇)``.

    Parameters
    ----------
    geom : (4,) [m]; params : (N_PARAMS,) model coefficients (layout :data:`MODEL`);
    theta, dtheta : (3,) [rad], [rad/s]; work : (N_WORK, 3, 3) scratch;
    p, jac, jdot : outputs of the kinematics (see ``kinematic_state``);
    m_out : (3, 3) [kg m²]; c_out : (3, 3) [N m s/rad], bias = C θ̇; g_out : (3,) [N m],
    the torque that holds the robot still.

    Returns
    -------
    int : kinematics status (0 when the terms were computed).
    """
    status = kinematic_state(geom, theta, dtheta, work, p, jac, jdot, sing_tol)
    if status != OK:
        return status
    terms_from_kinematics(
        params, geom[2], dtheta, work[W_U], work[W_W], jac, jdot, m_out, c_out, g_out
    )
    return OK


@njit_kernel
def terms_from_kinematics(params, rf, dtheta, u, w, jac, jdot, m_out, c_out, g_out):
    """M, C, G from kinematics already computed (``u``, ``w``, ``J``, ``J̇`` of
    ``kinematic_state``), so that two models of one geometry share one kinematics pass."""
    k_aa = params[P_K_AA]
    k_ab = params[P_K_AB]
    k_bb = params[P_K_BB]
    for i in range(3):
        for k in range(3):
            mm = 0.0
            cc = 0.0
            for m in range(3):
                mm += jac[m, i] * jac[m, k]
                cc += jac[m, i] * jdot[m, k]
            m_out[i, k] = k_bb * mm
            c_out[i, k] = k_bb * cc
        m_out[i, i] += params[P_I_JOINT] + k_aa * rf * rf
        c_out[i, i] += params[P_DAMPING]
    if k_ab != 0.0:
        for i in range(3):
            for k in range(3):
                uj = u[i, 0] * jac[0, k] + u[i, 1] * jac[1, k] + u[i, 2] * jac[2, k]
                ujd = u[i, 0] * jdot[0, k] + u[i, 1] * jdot[1, k] + u[i, 2] * jdot[2, k]
                m_out[i, k] += k_ab * uj
                m_out[k, i] += k_ab * uj
                c_out[i, k] += k_ab * ujd
                # J^T w_i θ̇_i goes into column i
                jw = jac[0, k] * w[i, 0] + jac[1, k] * w[i, 1] + jac[2, k] * w[i, 2]
                c_out[k, i] += k_ab * jw * dtheta[i]
    g = params[P_G]
    for i in range(3):  # elbow height z_i = -rf sin θ_i: ∂z_i/∂θ_i = u[i, 2] = -rf cos θ_i
        g_out[i] = params[P_MG_ELBOW] * g * u[i, 2] + params[P_MG_PLATFORM] * g * jac[2, i]


@njit_kernel
def solve3(a, b, work_inv, out):
    """``out = a⁻¹ b`` for a 3x3 ``a``; returns False when ``a`` is singular."""
    det = inv3(a, work_inv)
    if det == 0.0:
        return False
    for i in range(3):
        out[i] = work_inv[i, 0] * b[0] + work_inv[i, 1] * b[1] + work_inv[i, 2] * b[2]
    return True


@njit
def terms_batch(geom, params, theta, dtheta, m_out, c_out, g_out, status_out, sing_tol):
    """``model_terms`` over a batch: theta, dtheta (N, 3) -> M, C (N, 3, 3), G (N, 3)."""
    work = np.empty((N_WORK, 3, 3))
    p = np.empty(3)
    jac = np.empty((3, 3))
    jdot = np.empty((3, 3))
    for n in range(theta.shape[0]):
        status_out[n] = model_terms(
            geom,
            params,
            theta[n],
            dtheta[n],
            work,
            p,
            jac,
            jdot,
            m_out[n],
            c_out[n],
            g_out[n],
            sing_tol,
        )


# --- one step of the equations of motion, for the simulation loop --------------------

SINGULAR_MASS = 5  # status: M could not be inverted (cannot happen for valid robots)


@njit
def dynamics_work():
    """Fresh scratch ``(work, p, jac, jdot, m, c, g, f, minv)`` for :func:`forward_dynamics`
    and :func:`inverse_dynamics`: shapes (N_WORK, 3, 3), (3,), (3, 3) x 4, (3,) x 2, (3, 3).

    Call it once, before the loop, and pass the arrays one by one (unpacking the tuple at
    every call, or making views of one buffer there, costs 100-200 ns of reference
    counting per step, a fifth of the step).
    """
    work = np.empty((N_WORK, 3, 3))
    mat = np.empty((5, 3, 3))  # jac, jdot, m, c, minv: distinct C-contiguous rows
    vec = np.empty((3, 3))  # p, g, f
    return (work, vec[0], mat[0], mat[1], mat[2], mat[3], vec[1], vec[2], mat[4])


@njit_kernel
def forward_dynamics(
    geom, params, fparams, theta, dtheta, tau, work, p, jac, jdot, m, c, g, f, minv, qdd_out,
    sing_tol,
):  # fmt: skip
    """``θ̈ = M⁻¹ (τ - C θ̇ - G - F)`` [rad/s²] into ``qdd_out`` (3,); no allocation.

    ``fparams`` is a friction parameter vector (``friction_params(None)`` for none);
    ``work, p, jac, jdot, m, c, g, f, minv`` are scratch (:func:`dynamics_work`); on
    return ``m``, ``c``, ``g`` hold M, C, G and ``f`` the right-hand side. Returns the
    kinematics status, or SINGULAR_MASS.
    """
    status = model_terms(geom, params, theta, dtheta, work, p, jac, jdot, m, c, g, sing_tol)
    if status != OK:
        return status
    friction_torque(fparams, theta, dtheta, f)
    for i in range(3):
        f[i] = (
            tau[i] - (c[i, 0] * dtheta[0] + c[i, 1] * dtheta[1] + c[i, 2] * dtheta[2]) - g[i] - f[i]
        )
    if not solve3(m, f, minv, qdd_out):
        return SINGULAR_MASS
    return OK


@njit_kernel
def inverse_dynamics(
    geom, params, fparams, theta, dtheta, qdd, work, p, jac, jdot, m, c, g, f, minv, tau_out,
    sing_tol,
):  # fmt: skip
    """``τ = M θ̈ + C θ̇ + G + F`` [N m] into ``tau_out`` (3,); arguments as
    :func:`forward_dynamics` (``minv`` is unused)."""
    status = model_terms(geom, params, theta, dtheta, work, p, jac, jdot, m, c, g, sing_tol)
    if status != OK:
        return status
    friction_torque(fparams, theta, dtheta, f)
    for i in range(3):
        acc = g[i] + f[i]
        for k in range(3):
            acc += m[i, k] * qdd[k] + c[i, k] * dtheta[k]
        tau_out[i] = acc
    return OK
