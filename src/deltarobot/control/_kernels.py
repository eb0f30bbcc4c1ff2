"""Compiled control laws: one dispatcher, scalar code over the three joints.

:func:`control_law` is what the simulator's hot loop calls, at every RK4 stage
(continuous controller) or at the sample instants (sampled controller). It allocates
nothing; every intermediate is a scalar.

Gain-vector layouts (float64) are declared once below as :class:`~deltarobot._layout.Layout`
values, :data:`PD`, :data:`CSMC` and :data:`NFTSM` (their tables are in docs/controllers.md);
the ``PD_*``, ``CS_*`` and ``NF_*`` index constants and the gains classes' ``vector()``
come from them. ``sw`` is a switching code ``SW_*`` and ``sw_param`` its parameter (see
:class:`deltarobot.control.switching.Switching`).

Internal states ``z``: none except ANFTSMC, whose estimates are
``z = [b̂0_1, b̂0_2, b̂0_3, b̂1_1, b̂1_2, b̂1_3, b̂2_1, b̂2_2, b̂2_3]`` per joint (9 states)
or ``z = [b̂0, b̂1, b̂2]`` in the norm form of appendix E (3 states).
"""

from __future__ import annotations

import math

from .._jit import njit_kernel
from .._layout import Layout

# controller kinds
KIND_PD_GRAVITY = 0
KIND_COMPUTED_TORQUE = 1
KIND_CSMC = 2
KIND_RNFTSMC = 3
KIND_ANFTSMC = 4
KIND_ANFTSMC_NORM = 5

#: number of internal states per kind
N_STATES = (0, 0, 0, 0, 9, 3)

# return codes
OK = 0
UNKNOWN_KIND = 1

# switching functions
SW_SIGN = 0
SW_SATURATION = 1
SW_TANH = 2
SW_ARCTAN = 3

#: ``KIND_PD_GRAVITY``, ``KIND_COMPUTED_TORQUE``
PD = Layout(
    "PD gains",
    """
    kp[3] | N m/rad or 1/s²  | Kp per joint (PD with gravity; computed torque)
    kd[3] | N m s/rad or 1/s | Kd per joint (PD with gravity; computed torque)
    """,
)
PD_KP, PD_KD = PD.indices("kp", "kd")
PD_N = PD.size

#: ``KIND_CSMC``
CSMC = Layout(
    "CSMC gains",
    """
    lam[3]   | 1/s       | Λ, surface slopes, s = ė + Λ e
    k_pd[3]  | N m s/rad | K_pd, linear gain on s
    k_s[3]   | N m       | K_s, switching gain
    sw       | –         | switching code φ (`SW_*`)
    sw_param | –         | φ's parameter (Φ, ε or c)
    """,
)
CS_LAM, CS_KPD, CS_KS, CS_SW, CS_SWP = CSMC.indices("lam", "k_pd", "k_s", "sw", "sw_param")
CS_N = CSMC.size

#: ``KIND_RNFTSMC``, ``KIND_ANFTSMC``, ``KIND_ANFTSMC_NORM``; ``x0..x2`` are the known
#: bounds b_i (RNFTSMC) or the adaptation rates λ_i (ANFTSMC)
NFTSM = Layout(
    "NFTSMC gains",
    """
    alpha     | –             | α, exponent on e1, α > β
    beta      | –             | β, exponent on e2, 1 < β < 2
    k1        | rad^(1-α)     | k1, weight of sig(e1)^α
    k2        | s^β rad^(1-β) | k2, weight of sig(e2)^β
    k         | 1/s²          | k, linear reaching gain
    eta       | rad/s²        | η, margin of the switching gain
    x0        | rad/s²        | b0 (RNFTSMC) or λ0 (ANFTSMC)
    x1        | 1/s²          | b1 (RNFTSMC) or λ1 (ANFTSMC)
    x2        | 1/rad         | b2 (RNFTSMC) or λ2 (ANFTSMC)
    sw        | –             | switching code φ on s (`SW_*`)
    sw_param  | –             | φ's parameter
    sw2       | –             | switching code φ2 on e2 in the equivalent control
    sw2_param | –             | φ2's parameter
    """,
)
NF_ALPHA, NF_BETA, NF_K1, NF_K2, NF_K, NF_ETA = NFTSM.indices(
    "alpha", "beta", "k1", "k2", "k", "eta"
)
NF_X0, NF_X1, NF_X2 = NFTSM.indices("x0", "x1", "x2")
NF_SW, NF_SWP, NF_SW2, NF_SWP2 = NFTSM.indices("sw", "sw_param", "sw2", "sw2_param")
NF_N = NFTSM.size


@njit_kernel
def switch(code, param, x):
    """The switching function ``code`` (``SW_*``) with parameter ``param`` at ``x``."""
    if code == SW_TANH:
        return math.tanh(x / param)
    if code == SW_ARCTAN:
        return math.atan(param * x)
    if code == SW_SATURATION:
        y = x / param
        if y > 1.0:
            return 1.0
        if y < -1.0:
            return -1.0
        return y
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit_kernel
def sig(x, p):
    """``|x|^p sign(x)`` (thesis eq. 4.10); 0 at ``x = 0`` for ``p > 0``."""
    if x > 0.0:
        return x**p
    if x < 0.0:
        return -((-x) ** p)
    return 0.0


@njit_kernel
def apow(x, p):
    """``|x|^p`` for ``p > 0``, exactly 0 at ``x = 0``."""
    ax = abs(x)
    if ax == 0.0:
        return 0.0
    return ax**p


@njit_kernel
def _apply_model(m0, c0, g0, a0, a1, a2, v0, v1, v2, tau_out):
    """``τ = M0 a + C0 v + G0`` for scalar vectors ``a``, ``v``."""
    for i in range(3):
        tau_out[i] = (
            m0[i, 0] * a0
            + m0[i, 1] * a1
            + m0[i, 2] * a2
            + c0[i, 0] * v0
            + c0[i, 1] * v1
            + c0[i, 2] * v2
            + g0[i]
        )


@njit_kernel
def _pd_gravity(gains, q, dq, qd, dqd, g0, tau_out, s_out):
    for i in range(3):
        e = q[i] - qd[i]
        de = dq[i] - dqd[i]
        tau_out[i] = g0[i] - gains[PD_KP + i] * e - gains[PD_KD + i] * de
        s_out[i] = e


@njit_kernel
def _computed_torque(gains, q, dq, qd, dqd, ddqd, m0, c0, g0, tau_out, s_out):
    e0 = q[0] - qd[0]
    e1 = q[1] - qd[1]
    e2 = q[2] - qd[2]
    a0 = ddqd[0] - gains[PD_KD] * (dq[0] - dqd[0]) - gains[PD_KP] * e0
    a1 = ddqd[1] - gains[PD_KD + 1] * (dq[1] - dqd[1]) - gains[PD_KP + 1] * e1
    a2 = ddqd[2] - gains[PD_KD + 2] * (dq[2] - dqd[2]) - gains[PD_KP + 2] * e2
    _apply_model(m0, c0, g0, a0, a1, a2, dq[0], dq[1], dq[2], tau_out)
    s_out[0] = e0
    s_out[1] = e1
    s_out[2] = e2


@njit_kernel
def _csmc(gains, q, dq, qd, dqd, ddqd, m0, c0, g0, tau_out, s_out):
    # q̇_r = q̇_d - Λ e, q̈_r = q̈_d - Λ ė, s = ė + Λ e (eq. 4.12-4.16)
    l0 = gains[CS_LAM]
    l1 = gains[CS_LAM + 1]
    l2 = gains[CS_LAM + 2]
    e0 = q[0] - qd[0]
    e1 = q[1] - qd[1]
    e2 = q[2] - qd[2]
    de0 = dq[0] - dqd[0]
    de1 = dq[1] - dqd[1]
    de2 = dq[2] - dqd[2]
    _apply_model(
        m0,
        c0,
        g0,
        ddqd[0] - l0 * de0,
        ddqd[1] - l1 * de1,
        ddqd[2] - l2 * de2,
        dqd[0] - l0 * e0,
        dqd[1] - l1 * e1,
        dqd[2] - l2 * e2,
        tau_out,
    )
    s_out[0] = de0 + l0 * e0
    s_out[1] = de1 + l1 * e1
    s_out[2] = de2 + l2 * e2
    code = int(gains[CS_SW])
    par = gains[CS_SWP]
    for i in range(3):
        s = s_out[i]
        tau_out[i] -= gains[CS_KPD + i] * s + gains[CS_KS + i] * switch(code, par, s)


@njit_kernel
def _surface(q, dq, qd, dqd, i, alpha, beta, k1, k2):
    """Joint ``i``'s errors, its sliding variable and the powers the laws need:
    ``(e2, s, |e1|^(α-1), |e2|^(β-1), |e2|^(2-β))``, with two ``pow`` calls.

    ``s = e1 + k1 sig(e1)^α + k2 sig(e2)^β`` (eq. 4.24). The other powers follow by
    division, which is exact to an ulp and three times cheaper than ``pow``; every
    power is 0 at 0 because α > β > 1 > 2 - β > 0.
    """
    e1 = q[i] - qd[i]
    e2 = dq[i] - dqd[i]
    ae1 = abs(e1)
    ae2 = abs(e2)
    p1 = ae1 * ae1 if alpha == 2.0 else (ae1**alpha if ae1 > 0.0 else 0.0)
    p1m = p1 / ae1 if ae1 > 0.0 else 0.0
    p2 = ae2**beta if ae2 > 0.0 else 0.0
    s = e1 + k1 * math.copysign(p1, e1) + k2 * math.copysign(p2, e2)
    if p2 > 0.0:
        return e2, s, p1m, p2 / ae2, ae2 * ae2 / p2
    return e2, s, p1m, 0.0, 0.0


@njit_kernel
def _nftsmc(kind, gains, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out):
    alpha = gains[NF_ALPHA]
    beta = gains[NF_BETA]
    k1 = gains[NF_K1]
    k2 = gains[NF_K2]
    k = gains[NF_K]
    eta = gains[NF_ETA]
    code = int(gains[NF_SW])
    par = gains[NF_SWP]
    code2 = int(gains[NF_SW2])
    par2 = gains[NF_SWP2]
    inv_bk2 = 1.0 / (beta * k2)

    rho_norm = 0.0
    if kind == KIND_ANFTSMC_NORM:
        # the norm form needs ‖s‖, ‖e2‖, ‖q‖, ‖q̇‖ before any joint's gain is known
        ns2 = 0.0
        ne2 = 0.0
        nq2 = 0.0
        ndq2 = 0.0
        for i in range(3):
            e2, s, _, _, _ = _surface(q, dq, qd, dqd, i, alpha, beta, k1, k2)
            ns2 += s * s
            ne2 += e2 * e2
            nq2 += q[i] * q[i]
            ndq2 += dq[i] * dq[i]
        w = math.sqrt(ns2) * apow(math.sqrt(ne2), beta - 1.0)
        nq = math.sqrt(nq2)
        zdot_out[0] = gains[NF_X0] * w
        zdot_out[1] = gains[NF_X1] * w * nq
        zdot_out[2] = gains[NF_X2] * w * ndq2
        rho_norm = z[0] + z[1] * nq + z[2] * ndq2 + eta

    # a = q̈_d + v_eq + v_sw, τ = M0 a + C0 q̇ + G0 (eq. 4.43)
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    for i in range(3):
        e2, s, p1m, p2m, p2r = _surface(q, dq, qd, dqd, i, alpha, beta, k1, k2)
        s_out[i] = s
        aq = abs(q[i])
        dq2 = dq[i] * dq[i]
        if kind == KIND_RNFTSMC:
            rho = gains[NF_X0] + gains[NF_X1] * aq + gains[NF_X2] * dq2 + eta
        elif kind == KIND_ANFTSMC:
            rho = z[i] + z[3 + i] * aq + z[6 + i] * dq2 + eta
            w = abs(s) * p2m
            zdot_out[i] = gains[NF_X0] * w
            zdot_out[3 + i] = gains[NF_X1] * w * aq
            zdot_out[6 + i] = gains[NF_X2] * w * dq2
        else:
            rho = rho_norm
        v_eq = -inv_bk2 * p2r * (1.0 + alpha * k1 * p1m) * switch(code2, par2, e2)
        v_sw = -(k * s + rho * switch(code, par, s))
        a = ddqd[i] + v_eq + v_sw
        if i == 0:
            a0 = a
        elif i == 1:
            a1 = a
        else:
            a2 = a
    _apply_model(m0, c0, g0, a0, a1, a2, dq[0], dq[1], dq[2], tau_out)


@njit_kernel
def control_law(kind, gains, t, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out):
    """Evaluate the built-in controller ``kind`` once.

    Parameters
    ----------
    kind : int
        ``KIND_*`` code.
    gains : (n_gains,) float64
        The gains' ``vector()`` (layout in the module docstring).
    t : float
        Time [s] (unused by the built-in laws; kept for time-varying ones).
    q, dq : (3,) float64
        Joint angles [rad] and rates [rad/s].
    qd, dqd, ddqd : (3,) float64
        Reference angles [rad], rates [rad/s], accelerations [rad/s²].
    z : (n_states,) float64
        Internal state (may be empty).
    m0 : (3, 3) float64
        Controller-model inertia M0(q) [kg m²].
    c0 : (3, 3) float64
        Controller-model Coriolis matrix, damping included: bias ``C0 q̇`` [N m].
    g0 : (3,) float64
        Controller-model gravity torque G0(q) [N m].
    tau_out : (3,) float64, out
        Joint torques [N m].
    zdot_out : (n_states,) float64, out
        Time derivative of ``z``.
    s_out : (3,) float64, out
        The sliding variable (tracking error ``q - q_d`` [rad] for the baselines).

    Returns
    -------
    int
        ``OK``, or ``UNKNOWN_KIND`` (outputs untouched).
    """
    if kind == KIND_CSMC:
        _csmc(gains, q, dq, qd, dqd, ddqd, m0, c0, g0, tau_out, s_out)
    elif kind == KIND_RNFTSMC or kind == KIND_ANFTSMC or kind == KIND_ANFTSMC_NORM:
        _nftsmc(kind, gains, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out)
    elif kind == KIND_COMPUTED_TORQUE:
        _computed_torque(gains, q, dq, qd, dqd, ddqd, m0, c0, g0, tau_out, s_out)
    elif kind == KIND_PD_GRAVITY:
        _pd_gravity(gains, q, dq, qd, dqd, g0, tau_out, s_out)
    else:
        return UNKNOWN_KIND
    return OK
