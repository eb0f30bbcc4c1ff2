"""The one entry point of the compiled control laws: :func:`control_law`."""

from __future__ import annotations

from .._jit import njit_kernel
from . import _kernels as K
from ._primitives import saturate
from ._robust_kernels import (
    DOB_CS_OMEGA,
    DOB_NF_OMEGA,
    dob_correct,
    eso_derivative,
    super_twisting,
    tde_nftsmc,
    tde_record,
)


@njit_kernel
def control_law(
    kind, gains, t, period, tau_max, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out
):
    """Evaluate the built-in controller ``kind`` once, its torque saturated.

    Parameters
    ----------
    kind : int
        ``KIND_*`` code (:mod:`deltarobot.control._kernels`).
    gains : (n_gains,) float64
        The gains' ``vector()`` (layouts in ``_kernels`` and ``_robust_kernels``).
    t : float
        Time [s] (the time-varying surface's clock).
    period : float
        Control period [s] of a sampled controller, 0 for a continuous one; the
        sampled-only laws (TDE) need it.
    tau_max : float
        The actuator limit [N m]: ``|τ| <= tau_max`` (``inf``: none).
    q, dq : (3,) float64
        Joint angles [rad] and rates [rad/s] as measured.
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
        Joint torques [N m], within ``±tau_max``.
    zdot_out : (n_states,) float64, out
        Time derivative of ``z``.
    s_out : (3,) float64, out
        The sliding variable (tracking error ``q - q_d`` [rad] for the baselines).

    Returns
    -------
    int
        ``OK``, ``UNKNOWN_KIND`` or ``NEEDS_PERIOD`` (outputs then unspecified).
    """
    if kind == K.KIND_CSMC:
        K.csmc(gains, q, dq, qd, dqd, ddqd, m0, c0, g0, tau_out, s_out)
    elif kind == K.KIND_DOB_CSMC:  # the observer's rate in the law, its f̂ taken off
        K.csmc(gains, q, z[3:6], qd, dqd, ddqd, m0, c0, g0, tau_out, s_out)
        dob_correct(0, z, m0, tau_out)
    elif (
        kind == K.KIND_RNFTSMC
        or kind == K.KIND_ANFTSMC
        or kind == K.KIND_ANFTSMC_NORM
        or kind == K.KIND_TV_NFTSMC
    ):
        K.nftsmc(kind, gains, t, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out)
    elif kind == K.KIND_DOB_ANFTSMC:
        K.nftsmc(
            K.KIND_ANFTSMC, gains, t, q, z[12:15], qd, dqd, ddqd, z, m0, c0, g0, tau_out,
            zdot_out, s_out,
        )  # fmt: skip
        dob_correct(9, z, m0, tau_out)
    elif kind == K.KIND_TDE_NFTSMC:
        ok = tde_nftsmc(
            gains, period, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out
        )
        if not ok:
            return K.NEEDS_PERIOD
    elif kind == K.KIND_SUPER_TWISTING:
        super_twisting(gains, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_out, zdot_out, s_out)
    elif kind == K.KIND_COMPUTED_TORQUE:
        K.computed_torque(gains, q, dq, qd, dqd, ddqd, m0, c0, g0, tau_out, s_out)
    elif kind == K.KIND_PD_GRAVITY:
        K.pd_gravity(gains, q, dq, qd, dqd, g0, tau_out, s_out)
    else:
        return K.UNKNOWN_KIND
    saturate(tau_out, tau_max)
    if kind == K.KIND_DOB_CSMC:
        eso_derivative(0, gains[DOB_CS_OMEGA], q, z, m0, c0, g0, tau_out, zdot_out)
    elif kind == K.KIND_DOB_ANFTSMC:
        eso_derivative(9, gains[DOB_NF_OMEGA], q, z, m0, c0, g0, tau_out, zdot_out)
    elif kind == K.KIND_TDE_NFTSMC:
        tde_record(period, dq, z, tau_out, zdot_out)
    return K.OK
