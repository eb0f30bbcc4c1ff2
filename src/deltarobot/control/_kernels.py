"""Compiled control laws of the thesis and its baselines, scalar code over the three
joints, and the codes of every built-in controller.

:func:`deltarobot.control._law.control_law` dispatches to them; the simulator's hot loop
calls it at every RK4 stage (continuous controller) or at the sample instants (sampled
controller). They allocate nothing; every intermediate is a scalar.

Gain-vector layouts (float64) are declared once below as :class:`~deltarobot._layout.Layout`
values, :data:`PD`, :data:`CSMC` and :data:`NFTSM` (their tables are in docs/controllers.md);
the ``PD_*``, ``CS_*`` and ``NF_*`` index constants and the gains classes' ``vector()``
come from them. ``sw`` is a switching code ``SW_*`` and ``sw_param`` its parameter (see
:class:`deltarobot.control.switching.Switching`).

Internal states ``z``: none except ANFTSMC, whose estimates are
``z = [b̂0_1, b̂0_2, b̂0_3, b̂1_1, b̂1_2, b̂1_3, b̂2_1, b̂2_2, b̂2_3]`` per joint (9 states)
or ``z = [b̂0, b̂1, b̂2]`` in the norm form of appendix E (3 states), and TV-NFTSMC, whose
estimates are followed by the initial errors ``[e1(0) (3), e2(0) (3)]`` that its shift
starts from. The laws beyond the thesis are in :mod:`deltarobot.control._robust_kernels`.
"""

from __future__ import annotations

import math

from .._jit import njit_kernel
from .._layout import Layout, parse_entries
from ._primitives import apow, apply_model, switch

# controller kinds
KIND_PD_GRAVITY = 0
KIND_COMPUTED_TORQUE = 1
KIND_CSMC = 2
KIND_RNFTSMC = 3
KIND_ANFTSMC = 4
KIND_ANFTSMC_NORM = 5
KIND_DOB_CSMC = 6
KIND_DOB_ANFTSMC = 7
KIND_TDE_NFTSMC = 8
KIND_SUPER_TWISTING = 9
KIND_TV_NFTSMC = 10

#: number of internal states per kind
N_STATES = (0, 0, 0, 0, 9, 3, 9, 18, 10, 3, 15)

# return codes
OK = 0
UNKNOWN_KIND = 1
#: a sampled-only law (time-delay estimation) called without its control period
NEEDS_PERIOD = 2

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

#: ``KIND_TV_NFTSMC``: the NFTSMC gains (adaptation rates in ``x0..x2``) and the time
#: constant of the surface's shift
TV_NFTSM = Layout(
    "TV-NFTSMC gains",
    [
        *NFTSM.entries,
        *parse_entries("TV-NFTSMC gains", "tv_time | s | τ, time constant of the shift ψ"),
    ],
)
(NF_TV,) = TV_NFTSM.indices("tv_time")


@njit_kernel
def pd_gravity(gains, q, dq, qd, dqd, g0, tau_out, s_out):
    for i in range(3):
        e = q[i] - qd[i]
        de = dq[i] - dqd[i]
        tau_out[i] = g0[i] - gains[PD_KP + i] * e - gains[PD_KD + i] * de
        s_out[i] = e


@njit_kernel
def computed_torque(gains, q, dq, qd, dqd, ddqd, m0, c0, g0, tau_out, s_out):
    e0 = q[0] - qd[0]
    e1 = q[1] - qd[1]
    e2 = q[2] - qd[2]
    a0 = ddqd[0] - gains[PD_KD] * (dq[0] - dqd[0]) - gains[PD_KP] * e0
    a1 = ddqd[1] - gains[PD_KD + 1] * (dq[1] - dqd[1]) - gains[PD_KP + 1] * e1
    a2 = ddqd[2] - gains[PD_KD + 2] * (dq[2] - dqd[2]) - gains[PD_KP + 2] * e2
    apply_model(m0, c0, g0, a0, a1, a2, dq[0], dq[1], dq[2], tau_out)
    s_out[0] = e0
    s_out[1] = e1
    s_out[2] = e2


@njit_kernel
def csmc(gains, q, dq, qd, dqd, ddqd, m0, c0, g0, tau_out, s_out):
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
    apply_model(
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
def _surface(e1, e2, alpha, beta, k1, k2):
    """The sliding variable of errors ``e1``, ``e2`` and the powers the laws need:
    ``(s, |e1|^(α-1), |e2|^(β-1), |e2|^(2-β))``, with two ``pow`` calls.

    ``s = e1 + k1 sig(e1)^α + k2 sig(e2)^β`` (eq. 4.24). The other powers follow by
    division, which is exact to an ulp and three times cheaper than ``pow``; every
    power is 0 at 0 because α > β > 1 > 2 - β > 0.
    """
    ae1 = abs(e1)
    ae2 = abs(e2)
    p1 = ae1 * ae1 if alpha == 2.0 else (ae1**alpha if ae1 > 0.0 else 0.0)
    p1m = p1 / ae1 if ae1 > 0.0 else 0.0
    p2 = ae2**beta if ae2 > 0.0 else 0.0
    s = e1 + k1 * math.copysign(p1, e1) + k2 * math.copysign(p2, e2)
    if p2 > 0.0:
        return s, p1m, p2 / ae2, ae2 * ae2 / p2
    return s, p1m, 0.0, 0.0


@njit_kernel
def nftsm_acceleration(gains, e1, e2, ddqd, rho):
    """One joint's commanded acceleration of the NFTSM law (eq. 4.43) for the errors
    ``e1`` [rad], ``e2`` [rad/s], the reference acceleration ``ddqd`` and the switching
    gain ``rho`` [rad/s²]: ``(q̈_d + v_eq + v_sw, s, |e2|^(β-1))`` (gains: :data:`NFTSM`)."""
    alpha = gains[NF_ALPHA]
    beta = gains[NF_BETA]
    k1 = gains[NF_K1]
    k2 = gains[NF_K2]
    s, p1m, p2m, p2r = _surface(e1, e2, alpha, beta, k1, k2)
    phi2 = switch(int(gains[NF_SW2]), gains[NF_SWP2], e2)
    v_eq = -p2r * (1.0 + alpha * k1 * p1m) * phi2 / (beta * k2)
    v_sw = -(gains[NF_K] * s + rho * switch(int(gains[NF_SW]), gains[NF_SWP], s))
    return ddqd + v_eq + v_sw, s, p2m


@njit_kernel
def tv_shift(e0, de0, tc, t):
    """The time-varying surface's shift ``ψ(t) = (e0 + (ė0 + e0/τ) t) e^(-t/τ)`` of one
    joint and its two derivatives: ``ψ(0) = e0``, ``ψ̇(0) = ė0`` (the initial errors), so
    the shifted errors start on the surface, and ``ψ → 0`` with the time constant τ."""
    b = de0 + e0 / tc
    decay = math.exp(-t / tc)
    return (
        (e0 + b * t) * decay,
        (de0 - b * t / tc) * decay,
        (b * t / tc - (b + de0)) / tc * decay,
    )


@njit_kernel
def nftsmc(kind, gains, t, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out):
    alpha = gains[NF_ALPHA]
    beta = gains[NF_BETA]
    eta = gains[NF_ETA]

    rho_norm = 0.0
    if kind == KIND_ANFTSMC_NORM:
        # the norm form needs ‖s‖, ‖e2‖, ‖q‖, ‖q̇‖ before any joint's gain is known
        ns2 = 0.0
        ne2 = 0.0
        nq2 = 0.0
        ndq2 = 0.0
        for i in range(3):
            e2 = dq[i] - dqd[i]
            s, _, _, _ = _surface(q[i] - qd[i], e2, alpha, beta, gains[NF_K1], gains[NF_K2])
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
        psi, dpsi, ddpsi = 0.0, 0.0, 0.0
        if kind == KIND_TV_NFTSMC:
            psi, dpsi, ddpsi = tv_shift(z[9 + i], z[12 + i], gains[NF_TV], t)
            zdot_out[9 + i] = 0.0
            zdot_out[12 + i] = 0.0
        aq = abs(q[i])
        dq2 = dq[i] * dq[i]
        if kind == KIND_RNFTSMC:
            rho = gains[NF_X0] + gains[NF_X1] * aq + gains[NF_X2] * dq2 + eta
        elif kind == KIND_ANFTSMC_NORM:
            rho = rho_norm
        else:
            rho = z[i] + z[3 + i] * aq + z[6 + i] * dq2 + eta
        a, s, p2m = nftsm_acceleration(
            gains, q[i] - qd[i] - psi, dq[i] - dqd[i] - dpsi, ddqd[i] + ddpsi, rho
        )
        s_out[i] = s
        if kind == KIND_ANFTSMC or kind == KIND_TV_NFTSMC:
            w = abs(s) * p2m
            zdot_out[i] = gains[NF_X0] * w
            zdot_out[3 + i] = gains[NF_X1] * w * aq
            zdot_out[6 + i] = gains[NF_X2] * w * dq2
        if i == 0:
            a0 = a
        elif i == 1:
            a1 = a
        else:
            a2 = a
    apply_model(m0, c0, g0, a0, a1, a2, dq[0], dq[1], dq[2], tau_out)
