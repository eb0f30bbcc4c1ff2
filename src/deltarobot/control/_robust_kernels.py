"""Compiled laws beyond the thesis, for a real drive: an extended-state disturbance
observer under CSMC and ANFTSMC, time-delay estimation (TDE) under NFTSM, and the
super-twisting algorithm. Equations and sources: docs/controllers.md.

Gain layouts (float64) are declared here as :class:`~deltarobot._layout.Layout` values:
:data:`DOB_CSMC` and :data:`DOB_NFTSM` (the base law's gains, then the observer's
bandwidth), :data:`TDE_NFTSM` (the NFTSM gains, then M̄ and the estimate's filter),
:data:`STA`. States ``z``:

* DOB: the observer ``[q̂ (3), q̇̂ (3), f̂ (3)]``, after ANFTSMC's 9 estimates for
  DOB-ANFTSMC;
* TDE: ``[q̇_prev (3), τ_prev (3), Ĥ (3), started]``, advanced once per control period;
* super-twisting: the integral term ``w`` (3).

The laws write their torque before saturation; the dispatcher
(:func:`deltarobot.control._law.control_law`) saturates it and then hands the saturated
torque to the states that need it: :func:`eso_derivative` (the observer's input) and
:func:`tde_record` (TDE's τ_prev).
"""

from __future__ import annotations

import math

from .._jit import njit_kernel
from .._layout import Layout, parse_entries
from ._kernels import CS_N, CSMC, NF_ETA, NF_N, NFTSM, nftsm_acceleration
from ._primitives import apply_model, solve3

_OBSERVER = "observer_bandwidth | rad/s | ω_o, bandwidth of the extended state observer"

#: ``KIND_DOB_CSMC``: the CSMC gains, then the observer's bandwidth
DOB_CSMC = Layout("DOB-CSMC gains", [*CSMC.entries, *parse_entries("DOB-CSMC", _OBSERVER)])
#: ``KIND_DOB_ANFTSMC``: the ANFTSMC gains, then the observer's bandwidth
DOB_NFTSM = Layout("DOB-ANFTSMC gains", [*NFTSM.entries, *parse_entries("DOB", _OBSERVER)])
(DOB_CS_OMEGA,) = DOB_CSMC.indices("observer_bandwidth")
(DOB_NF_OMEGA,) = DOB_NFTSM.indices("observer_bandwidth")
assert DOB_CS_OMEGA == CS_N and DOB_NF_OMEGA == NF_N  # the base law reads its prefix

#: ``KIND_TDE_NFTSMC``: the NFTSM gains (``x0..x2`` unused), then M̄ and the filter
TDE_NFTSM = Layout(
    "TDE-NFTSMC gains",
    [
        *NFTSM.entries,
        *parse_entries(
            "TDE-NFTSMC gains",
            """
            m_bar[3]  | kg m² | M̄, constant diagonal inertia (zeros: the model's M0(q))
            filter_hz | Hz    | cut-off of the first-order low-pass on Ĥ (0: none)
            """,
        ),
    ],
)
TDE_MBAR, TDE_FILTER = TDE_NFTSM.indices("m_bar", "filter_hz")

#: ``KIND_SUPER_TWISTING``
STA = Layout(
    "super-twisting gains",
    """
    lam[3] | 1/s              | Λ, surface slopes, s = ė + Λ e [rad/s]
    k1[3]  | rad^½ s^-3/2     | k1, gain on |s|^½ sign(s)
    k2[3]  | rad/s³           | k2, rate of the integral term, ẇ = -k2 sign(s)
    k[3]   | 1/s              | k, linear gain on s
    """,
)
ST_LAM, ST_K1, ST_K2, ST_K = STA.indices("lam", "k1", "k2", "k")


@njit_kernel
def dob_correct(offset, z, m0, tau_out):
    """Subtract the observer's ``M0 f̂`` from the base law's torque (the commanded
    acceleration less the estimated lumped acceleration ``f̂``)."""
    f0 = z[offset + 6]
    f1 = z[offset + 7]
    f2 = z[offset + 8]
    for i in range(3):
        tau_out[i] -= m0[i, 0] * f0 + m0[i, 1] * f1 + m0[i, 2] * f2


@njit_kernel
def eso_derivative(offset, omega, q, z, m0, c0, g0, tau, zdot_out):
    """The linear extended state observer of each joint (Han; Gao 2003, bandwidth
    parameterisation ``l = (3ω, 3ω², ω³)``) on the model ``q̈ = M0⁻¹(τ - C0 q̇ - G0) + f``:
    ``q̂' = q̇̂ + l1 ε``, ``q̇̂' = f̂ + a_nom + l2 ε``, ``f̂' = l3 ε``, ``ε = q - q̂``
    (``a_nom = 0`` for an ``M0`` that is not positive definite, which the controller's
    models never give)."""
    xv0 = z[offset + 3]
    xv1 = z[offset + 4]
    xv2 = z[offset + 5]
    r = (
        tau[0] - (c0[0, 0] * xv0 + c0[0, 1] * xv1 + c0[0, 2] * xv2) - g0[0],
        tau[1] - (c0[1, 0] * xv0 + c0[1, 1] * xv1 + c0[1, 2] * xv2) - g0[1],
        tau[2] - (c0[2, 0] * xv0 + c0[2, 1] * xv1 + c0[2, 2] * xv2) - g0[2],
    )
    _, a0, a1, a2 = solve3(m0, r[0], r[1], r[2])
    l1 = 3.0 * omega
    l2 = 3.0 * omega * omega
    l3 = omega * omega * omega
    for i in range(3):
        eps = q[i] - z[offset + i]
        a = a0 if i == 0 else (a1 if i == 1 else a2)
        zdot_out[offset + i] = z[offset + 3 + i] + l1 * eps
        zdot_out[offset + 3 + i] = z[offset + 6 + i] + a + l2 * eps
        zdot_out[offset + 6 + i] = l3 * eps


@njit_kernel
def tde_nftsmc(gains, period, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out):
    """TDE with NFTSM (Jin, Lee, Chang & Choi 2009): ``τ = M̄ u + Ĥ``, ``u`` the NFTSM
    acceleration with the switching gain η, ``Ĥ = LPF[τ_prev - M̄ (q̇ - q̇_prev)/T]``
    (the model's ``C0 q̇ + G0`` at the first sample). Ĥ goes into ``zdot_out[6:9]`` for
    :func:`tde_record`. Returns False without a control period."""
    if not period > 0.0:
        return False
    eta = gains[NF_ETA]
    u0, s_out[0], _ = nftsm_acceleration(gains, q[0] - qd[0], dq[0] - dqd[0], ddqd[0], eta)
    u1, s_out[1], _ = nftsm_acceleration(gains, q[1] - qd[1], dq[1] - dqd[1], ddqd[1], eta)
    u2, s_out[2], _ = nftsm_acceleration(gains, q[2] - qd[2], dq[2] - dqd[2], ddqd[2], eta)
    u = (u0, u1, u2)
    model = gains[TDE_MBAR] == 0.0
    acc = ((dq[0] - z[0]) / period, (dq[1] - z[1]) / period, (dq[2] - z[2]) / period)
    cutoff = gains[TDE_FILTER]
    blend = 1.0 - math.exp(-2.0 * math.pi * cutoff * period) if cutoff > 0.0 else 1.0
    for i in range(3):
        if model:
            mu = m0[i, 0] * u[0] + m0[i, 1] * u[1] + m0[i, 2] * u[2]
            macc = m0[i, 0] * acc[0] + m0[i, 1] * acc[1] + m0[i, 2] * acc[2]
        else:
            mu = gains[TDE_MBAR + i] * u[i]
            macc = gains[TDE_MBAR + i] * acc[i]
        if z[9] == 0.0:
            h = c0[i, 0] * dq[0] + c0[i, 1] * dq[1] + c0[i, 2] * dq[2] + g0[i]
        else:
            h = z[6 + i] + blend * (z[3 + i] - macc - z[6 + i])
        zdot_out[6 + i] = h
        tau_out[i] = mu + h
    return True


@njit_kernel
def super_twisting(gains, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out):
    """Super-twisting on ``s = ė + Λ e`` (Levant 1993; Moreno & Osorio 2012, with a
    linear term): ``a = q̈_d - Λ ė - k1 |s|^½ sign(s) - k s + w``, ``ẇ = -k2 sign(s)``,
    ``τ = M0 a + C0 q̇ + G0``."""
    a0 = _sta_joint(gains, 0, q, dq, qd, dqd, ddqd, z, zdot_out, s_out)
    a1 = _sta_joint(gains, 1, q, dq, qd, dqd, ddqd, z, zdot_out, s_out)
    a2 = _sta_joint(gains, 2, q, dq, qd, dqd, ddqd, z, zdot_out, s_out)
    apply_model(m0, c0, g0, a0, a1, a2, dq[0], dq[1], dq[2], tau_out)


@njit_kernel
def _sta_joint(gains, i, q, dq, qd, dqd, ddqd, z, zdot_out, s_out):
    """Joint ``i``'s super-twisting acceleration; its ``ẇ`` and ``s`` into the outputs."""
    e1 = q[i] - qd[i]
    e2 = dq[i] - dqd[i]
    lam = gains[ST_LAM + i]
    s = e2 + lam * e1
    sgn = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
    zdot_out[i] = -gains[ST_K2 + i] * sgn
    s_out[i] = s
    root = gains[ST_K1 + i] * math.sqrt(abs(s)) * sgn
    return ddqd[i] - lam * e2 - root - gains[ST_K + i] * s + z[i]


@njit_kernel
def tde_record(period, dq, z, tau, zdot_out):
    """TDE's states after the saturated torque ``tau`` is known: the next sample's
    ``q̇_prev``, ``τ_prev``, ``Ĥ`` (from ``zdot_out[6:9]``) and ``started``, written as the
    derivative that forward Euler over ``period`` turns into them."""
    for i in range(3):
        zdot_out[i] = (dq[i] - z[i]) / period
        zdot_out[3 + i] = (tau[i] - z[3 + i]) / period
        zdot_out[6 + i] = (zdot_out[6 + i] - z[6 + i]) / period
    zdot_out[9] = (1.0 - z[9]) / period
