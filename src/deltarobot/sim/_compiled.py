"""The compiled simulation loop: plant, controller model, controller and RK4 in one kernel.

Time grid: ``N`` steps of ``h``. References come precomputed on the half-step grid,
index ``2k`` at ``t_k`` and ``2k + 1`` at ``t_k + h/2`` (arrays ``(2N + 1, 3)``), so the
loop never calls inverse kinematics; disturbances, payload and sensor noise are
evaluated in the loop from a few parameters, so that a batch of thousands of runs
needs no per-run time series as input.

The controller runs in one of two ways, both as the thesis needs them:

* ``CONTINUOUS``: the control law and its internal-state derivative are evaluated at
  every RK4 stage and the states ``z`` are integrated with the plant (what Simulink's
  ode4 does with continuous blocks);
* ``SAMPLED``: the law is evaluated every ``ratio`` steps on the (optionally noisy,
  quantised, delayed) measurement, the torque is held (zero-order hold) and ``z`` is
  advanced by forward Euler over the control period, as a digital drive does.

The kernel returns a status (0 ok, a kinematics status of ``_kinematics_kernels``, or
``DIVERGED`` for a non-finite or runaway state) and the step at which it stopped.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit, njit_parallel, prange
from .._kinematics_kernels import N_WORK
from ..control._kernels import control_law
from ..dynamics._kernels import N_PARAMS, P_K_BB, P_MG_PLATFORM, model_terms

CONTINUOUS = 0
SAMPLED = 1
DIVERGED = 100
MAX_RATE = 1.0e3  # rad/s: a joint faster than this is a runaway, not a robot
SING_TOL = 1e-9

# per-run scalar settings, a float vector so batches can vary them
R_PAYLOAD_MASS, R_PAYLOAD_PERIOD, R_PAYLOAD_DUTY, R_PAYLOAD_PHASE = 0, 1, 2, 3
R_NOISE_Q, R_NOISE_DQ, R_QUANTUM, R_DELAY, R_SEED = 4, 5, 6, 7, 8
N_RUN = 9

# rows of the (N_M33, 3, 3) scratch
_M, _C, _JAC, _JDOT, _M0, _C0, _INV = 0, 1, 2, 3, 4, 5, 6
N_M33 = 7
# rows of the (N_V3, 3) scratch
_G, _G0, _P, _RHS, _TAU, _TD, _QM, _DQM = 0, 1, 2, 3, 4, 5, 6, 7
N_V3 = 8


@njit
def disturbance(dist, t, out):
    """Sum of sinusoids per joint: ``dist[j, k] = (amplitude [N m], ω [rad/s], phase [rad])``."""
    for j in range(3):
        acc = 0.0
        for k in range(dist.shape[1]):
            acc += dist[j, k, 0] * math.sin(dist[j, k, 1] * t + dist[j, k, 2])
        out[j] = acc


@njit
def payload_mass(run, t):
    """Extra platform mass [kg] of a square-wave pick-and-drop payload at time ``t``."""
    mass = run[R_PAYLOAD_MASS]
    if mass == 0.0:
        return 0.0
    phase = (t / run[R_PAYLOAD_PERIOD] + run[R_PAYLOAD_PHASE]) % 1.0
    return mass if phase < run[R_PAYLOAD_DUTY] else 0.0


@njit
def _solve_spd(m, rhs, inv, out):
    """``out = m⁻¹ rhs`` by cofactors; False unless ``m`` is positive definite enough to invert."""
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    det = m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02
    if not det > 0.0:
        return False
    inv[0, 0] = c00
    inv[1, 0] = c01
    inv[2, 0] = c02
    inv[0, 1] = m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]
    inv[1, 1] = m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]
    inv[2, 1] = m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]
    inv[0, 2] = m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]
    inv[1, 2] = m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]
    inv[2, 2] = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    for i in range(3):
        out[i] = (inv[i, 0] * rhs[0] + inv[i, 1] * rhs[1] + inv[i, 2] * rhs[2]) / det
    return True


@njit
def _controller(
    geom,
    cparams,
    frozen,
    fixed,
    kind,
    gains,
    tlim,
    t,
    q,
    dq,
    qd,
    dqd,
    ddqd,
    z,
    zdot,
    tau,
    s,
    kin,
    m33,
    v3,
):
    """Controller torque (saturated to ±tlim) and ż at a measured state; returns status."""
    if frozen:
        m33[_M0, :, :] = fixed[0]
        m33[_C0, :, :] = fixed[1]
        v3[_G0, :] = fixed[2, 0]
    else:
        st = model_terms(
            geom,
            cparams,
            q,
            dq,
            kin,
            v3[_P],
            m33[_JAC],
            m33[_JDOT],
            m33[_M0],
            m33[_C0],
            v3[_G0],
            SING_TOL,
        )
        if st != 0:
            return st
    control_law(kind, gains, t, q, dq, qd, dqd, ddqd, z, m33[_M0], m33[_C0], v3[_G0], tau, zdot, s)
    for i in range(3):
        if tau[i] > tlim:
            tau[i] = tlim
        elif tau[i] < -tlim:
            tau[i] = -tlim
    return 0


@njit
def _plant(geom, pparams, pp, run, dist, t, q, dq, tau, ddq, kin, m33, v3):
    """Plant acceleration θ̈ [rad/s²] under ``tau`` plus the disturbance; returns status."""
    extra = payload_mass(run, t)
    for i in range(N_PARAMS):
        pp[i] = pparams[i]
    pp[P_K_BB] += extra
    pp[P_MG_PLATFORM] += extra
    st = model_terms(
        geom, pp, q, dq, kin, v3[_P], m33[_JAC], m33[_JDOT], m33[_M], m33[_C], v3[_G], SING_TOL
    )
    if st != 0:
        return st
    disturbance(dist, t, v3[_TD])
    rhs = v3[_RHS]
    c = m33[_C]
    for i in range(3):
        rhs[i] = (
            tau[i] + v3[_TD, i] - v3[_G, i] - (c[i, 0] * dq[0] + c[i, 1] * dq[1] + c[i, 2] * dq[2])
        )
    if not _solve_spd(m33[_M], rhs, m33[_INV], ddq):
        return DIVERGED
    return 0


@njit
def _derivative(
    geom,
    pparams,
    pp,
    cparams,
    frozen,
    fixed,
    kind,
    gains,
    tlim,
    run,
    dist,
    t,
    x,
    qd,
    dqd,
    ddqd,
    continuous,
    tau,
    s,
    dx,
    kin,
    m33,
    v3,
):
    """dx/dt of the state ``x = [q, q̇, z]``; continuous control recomputes ``tau`` here."""
    nz = x.shape[0] - 6
    q = x[0:3]
    dq = x[3:6]
    if continuous:
        st = _controller(
            geom,
            cparams,
            frozen,
            fixed,
            kind,
            gains,
            tlim,
            t,
            q,
            dq,
            qd,
            dqd,
            ddqd,
            x[6:],
            dx[6:],
            tau,
            s,
            kin,
            m33,
            v3,
        )
        if st != 0:
            return st
    else:
        for i in range(nz):
            dx[6 + i] = 0.0
    for i in range(3):
        dx[i] = dq[i]
    return _plant(geom, pparams, pp, run, dist, t, q, dq, tau, dx[3:6], kin, m33, v3)


@njit
def _finite(x):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    for i in range(3, 6):
        if abs(x[i]) > MAX_RATE:
            return False
    return True


@njit
def run_one(
    geom,
    pparams,
    cparams,
    frozen,
    fixed,
    kind,
    gains,
    nz,
    tlim,
    run,
    dist,
    x0,
    h,
    n_steps,
    mode,
    ratio,
    q_ref,
    dq_ref,
    ddq_ref,
    out_x,
    out_tau,
    out_s,
    out_p,
):
    """Simulate one closed loop; returns ``(status, last_good_step)``.

    Parameters
    ----------
    geom : (4,) [m]; pparams, cparams : (N_PARAMS,) plant and controller-model coefficients;
    frozen : bool, use ``fixed = [M0, C0, [G0, 0, 0]]`` (3, 3, 3) instead of ``cparams``;
    kind : int controller code; gains : (G,); nz : number of controller states;
    tlim : torque limit [N m]; run : (N_RUN,) per-run settings; dist : (3, K, 3);
    x0 : (6 + nz,) initial ``[q, q̇, z]``; h : step [s]; n_steps : N;
    mode : CONTINUOUS or SAMPLED; ratio : control period in steps (SAMPLED);
    q_ref, dq_ref, ddq_ref : (2N + 1, 3) on the half-step grid;
    out_x : (N + 1, 6 + nz); out_tau, out_s, out_p : (N + 1, 3) torque [N m], sliding
    variable, platform position [m] (rows past a failure are left untouched).
    """
    n = 6 + nz
    kin = np.empty((N_WORK, 3, 3))
    m33 = np.empty((N_M33, 3, 3))
    v3 = np.empty((N_V3, 3))
    pp = np.empty(N_PARAMS)
    x = x0.copy()
    xt = np.empty(n)
    k1 = np.zeros(n)
    k2 = np.zeros(n)
    k3 = np.zeros(n)
    k4 = np.zeros(n)
    tau = np.zeros(3)
    s = np.zeros(3)
    s_dummy = np.zeros(3)
    tau_stage = np.zeros(3)
    zdot = np.zeros(max(nz, 1))[:nz]
    continuous = mode == CONTINUOUS
    # sampled-control measurement chain
    n_samples = n_steps // ratio + 2
    meas = np.zeros((n_samples, 6))
    delay = int(run[R_DELAY])
    quantum = run[R_QUANTUM]
    noisy = run[R_NOISE_Q] > 0.0 or run[R_NOISE_DQ] > 0.0
    if noisy:
        # numba's legacy generator is per thread, so seeding per run is reproducible in prange
        np.random.seed(int(run[R_SEED]))  # noqa: NPY002
    out_x[0, :] = x
    for k in range(n_steps + 1):
        t = k * h
        i0 = 2 * k
        if not continuous and k % ratio == 0:
            j = k // ratio
            for i in range(3):
                qm = x[i]
                dqm = x[3 + i]
                if noisy:
                    qm += run[R_NOISE_Q] * np.random.standard_normal()  # noqa: NPY002
                    dqm += run[R_NOISE_DQ] * np.random.standard_normal()  # noqa: NPY002
                if quantum > 0.0:
                    qm = quantum * math.floor(qm / quantum + 0.5)
                meas[j, i] = qm
                meas[j, 3 + i] = dqm
            jd = j - delay if j >= delay else 0
            st = _controller(
                geom,
                cparams,
                frozen,
                fixed,
                kind,
                gains,
                tlim,
                t,
                meas[jd, 0:3],
                meas[jd, 3:6],
                q_ref[i0],
                dq_ref[i0],
                ddq_ref[i0],
                x[6:],
                zdot,
                tau,
                s,
                kin,
                m33,
                v3,
            )
            if st != 0:
                return st, k
            for i in range(nz):
                x[6 + i] += ratio * h * zdot[i]
        # stage 1 at t_k; in continuous mode this also gives the logged torque
        st = _derivative(
            geom,
            pparams,
            pp,
            cparams,
            frozen,
            fixed,
            kind,
            gains,
            tlim,
            run,
            dist,
            t,
            x,
            q_ref[i0],
            dq_ref[i0],
            ddq_ref[i0],
            continuous,
            tau,
            s,
            k1,
            kin,
            m33,
            v3,
        )
        if st != 0:
            return st, k
        out_tau[k, :] = tau
        out_s[k, :] = s
        out_p[k, :] = v3[_P]
        if k == n_steps:
            break
        for i in range(n):
            xt[i] = x[i] + 0.5 * h * k1[i]
        if not continuous:
            tau_stage[:] = tau
        st = _derivative(
            geom,
            pparams,
            pp,
            cparams,
            frozen,
            fixed,
            kind,
            gains,
            tlim,
            run,
            dist,
            t + 0.5 * h,
            xt,
            q_ref[i0 + 1],
            dq_ref[i0 + 1],
            ddq_ref[i0 + 1],
            continuous,
            tau_stage,
            s_dummy,
            k2,
            kin,
            m33,
            v3,
        )
        if st != 0:
            return st, k
        for i in range(n):
            xt[i] = x[i] + 0.5 * h * k2[i]
        st = _derivative(
            geom,
            pparams,
            pp,
            cparams,
            frozen,
            fixed,
            kind,
            gains,
            tlim,
            run,
            dist,
            t + 0.5 * h,
            xt,
            q_ref[i0 + 1],
            dq_ref[i0 + 1],
            ddq_ref[i0 + 1],
            continuous,
            tau_stage,
            s_dummy,
            k3,
            kin,
            m33,
            v3,
        )
        if st != 0:
            return st, k
        for i in range(n):
            xt[i] = x[i] + h * k3[i]
        st = _derivative(
            geom,
            pparams,
            pp,
            cparams,
            frozen,
            fixed,
            kind,
            gains,
            tlim,
            run,
            dist,
            t + h,
            xt,
            q_ref[i0 + 2],
            dq_ref[i0 + 2],
            ddq_ref[i0 + 2],
            continuous,
            tau_stage,
            s_dummy,
            k4,
            kin,
            m33,
            v3,
        )
        if st != 0:
            return st, k
        for i in range(n):
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if not _finite(x):
            return DIVERGED, k + 1
        out_x[k + 1, :] = x
    return 0, n_steps


@njit_parallel
def run_batch(
    geom,
    pparams,
    cparams,
    frozen,
    fixed,
    kind,
    gains,
    nz,
    tlim,
    run,
    dist,
    x0,
    h,
    n_steps,
    mode,
    ratio,
    q_ref,
    dq_ref,
    ddq_ref,
    out_x,
    out_tau,
    out_s,
    out_p,
    status,
    last_step,
):
    """``run_one`` for a batch, in parallel over its first axis.

    Per-run inputs carry a leading batch axis: pparams, cparams (B, N_PARAMS), gains (B, G),
    run (B, N_RUN), dist (B, 3, K, 3), x0 (B, 6 + nz); outputs likewise.
    """
    for b in prange(pparams.shape[0]):
        st, last = run_one(
            geom,
            pparams[b],
            cparams[b],
            frozen,
            fixed,
            kind,
            gains[b],
            nz,
            tlim,
            run[b],
            dist[b],
            x0[b],
            h,
            n_steps,
            mode,
            ratio,
            q_ref,
            dq_ref,
            ddq_ref,
            out_x[b],
            out_tau[b],
            out_s[b],
            out_p[b],
        )
        status[b] = st
        last_step[b] = last
