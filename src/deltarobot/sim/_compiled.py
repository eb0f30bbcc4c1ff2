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

from .._jit import njit, njit_kernel, njit_parallel, prange
from .._kinematics_kernels import N_WORK, W_U, W_W, kinematic_state
from ..control._kernels import control_law
from ..dynamics._kernels import N_PARAMS, P_K_BB, P_MG_PLATFORM, model_terms, terms_from_kinematics
from ..dynamics.friction import N_FRICTION_PARAMS, friction_torque
from ..kinematics import DIRECT_SINGULARITY_TOL

CONTINUOUS = 0
SAMPLED = 1
DIVERGED = 100
MAX_RATE = 1.0e3  # rad/s: a joint faster than this is a runaway, not a robot
SING_TOL = DIRECT_SINGULARITY_TOL

# per-run scalar settings, a float vector so batches can vary them
R_PAYLOAD_MASS, R_PAYLOAD_PERIOD, R_PAYLOAD_DUTY, R_PAYLOAD_PHASE = 0, 1, 2, 3
R_NOISE_Q, R_NOISE_DQ, R_QUANTUM, R_DELAY, R_SEED = 4, 5, 6, 7, 8
R_FRICTION = 9  # then N_FRICTION_PARAMS entries: the plant's joint friction (zeros: none)
N_RUN = R_FRICTION + N_FRICTION_PARAMS


@njit_kernel
def disturbance(dist, t, out):
    """Sum of sinusoids per joint: ``dist[j, k] = (amplitude [N m], ω [rad/s], phase [rad])``."""
    for j in range(3):
        acc = 0.0
        for k in range(dist.shape[1]):
            acc += dist[j, k, 0] * math.sin(dist[j, k, 1] * t + dist[j, k, 2])
        out[j] = acc


@njit_kernel
def payload_mass(run, t):
    """Extra platform mass [kg] of a square-wave pick-and-drop payload at time ``t``."""
    mass = run[R_PAYLOAD_MASS]
    if mass == 0.0:
        return 0.0
    phase = (t / run[R_PAYLOAD_PERIOD] + run[R_PAYLOAD_PHASE]) % 1.0
    return mass if phase < run[R_PAYLOAD_DUTY] else 0.0


@njit_kernel
def _solve_spd(m, rhs, out):
    """``out = m⁻¹ rhs`` by cofactors; False unless ``m`` has a positive determinant."""
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    det = m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02
    if not det > 0.0:
        return False
    c11 = m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]
    c12 = m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]
    c22 = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    c10 = m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]
    c20 = m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]
    c21 = m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]
    out[0] = (c00 * rhs[0] + c10 * rhs[1] + c20 * rhs[2]) / det
    out[1] = (c01 * rhs[0] + c11 * rhs[1] + c21 * rhs[2]) / det
    out[2] = (c02 * rhs[0] + c12 * rhs[1] + c22 * rhs[2]) / det
    return True


@njit_kernel
def _saturate(tau, tlim):
    for i in range(3):
        if tau[i] > tlim:
            tau[i] = tlim
        elif tau[i] < -tlim:
            tau[i] = -tlim


@njit_kernel
def controller_step(
    geom, cparams, frozen, fixed, kind, gains, tlim, t, q, dq, qd, dqd, ddqd, z, zdot, tau, s,
    kin, p, jac, jdot, m0, c0, g0
):
    """The control law at a measured state, from the controller's model (configuration
    dependent, or frozen in ``fixed``), saturated to ±tlim; returns a status."""
    if frozen:
        control_law(
            kind, gains, t, q, dq, qd, dqd, ddqd, z, fixed[0], fixed[1], fixed[2, 0], tau, zdot, s
        )
    else:
        st = model_terms(geom, cparams, q, dq, kin, p, jac, jdot, m0, c0, g0, SING_TOL)
        if st != 0:
            return st
        control_law(kind, gains, t, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau, zdot, s)
    _saturate(tau, tlim)
    return 0


@njit_kernel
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
    geom, pparams, cparams, frozen, fixed, kind, gains, nz, tlim, run, dist, x0, h, n_steps,
    mode, ratio, q_ref, dq_ref, ddq_ref, out_x, out_tau, out_s, out_p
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
    # scratch, allocated once; views are taken here, never inside the step
    kin = np.empty((N_WORK, 3, 3))
    u = kin[W_U]
    w = kin[W_W]
    p = np.empty(3)
    jac = np.empty((3, 3))
    jdot = np.empty((3, 3))
    m = np.empty((3, 3))
    c = np.empty((3, 3))
    g = np.empty(3)
    m0 = np.empty((3, 3))
    c0 = np.empty((3, 3))
    g0 = np.empty(3)
    fm = fixed[0].copy()
    fc = fixed[1].copy()
    fg = fixed[2, 0].copy()
    rhs = np.empty(3)
    acc = np.empty(3)
    td = np.empty(3)
    pp = np.empty(N_PARAMS)
    q = np.empty(3)
    dq = np.empty(3)
    qd = np.empty(3)
    dqd = np.empty(3)
    ddqd = np.empty(3)
    z = np.empty(nz)
    zdot = np.zeros(nz)
    x = x0.copy()
    xt = np.empty(n)
    tau = np.zeros(3)
    s = np.zeros(3)
    s_stage = np.zeros(3)
    tau_stage = np.zeros(3)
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
    fric = run[R_FRICTION : R_FRICTION + N_FRICTION_PARAMS]
    has_friction = False
    for i in range(N_FRICTION_PARAMS):
        if fric[i] != 0.0:
            has_friction = True
    fr = np.zeros(3)
    kbuf = np.zeros((4, n))
    stage_dt = (0.0, 0.5 * h, 0.5 * h, h)
    stage_ref = (0, 1, 1, 2)
    rf = geom[2]
    out_x[0, :] = x
    for k in range(n_steps + 1):
        t = k * h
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
            for i in range(3):
                q[i] = meas[jd, i]
                dq[i] = meas[jd, 3 + i]
                qd[i] = q_ref[2 * k, i]
                dqd[i] = dq_ref[2 * k, i]
                ddqd[i] = ddq_ref[2 * k, i]
            for i in range(nz):
                z[i] = x[6 + i]
            st = controller_step(
                geom, cparams, frozen, fixed, kind, gains, tlim, t, q, dq, qd, dqd, ddqd, z,
                zdot, tau, s, kin, p, jac, jdot, m0, c0, g0
            )
            if st != 0:
                return st, k
            for i in range(nz):
                x[6 + i] += ratio * h * zdot[i]
        # the four RK4 stages, written out here rather than in a function: a call with
        # thirty array arguments costs more than the stage's arithmetic
        for stg in range(4):
            ts = t + stage_dt[stg]
            ri = 2 * k + stage_ref[stg]
            if stg == 0:
                for i in range(n):
                    xt[i] = x[i]
            else:
                for i in range(n):
                    xt[i] = x[i] + stage_dt[stg] * kbuf[stg - 1, i]
            for i in range(3):
                q[i] = xt[i]
                dq[i] = xt[3 + i]
            for i in range(nz):
                z[i] = xt[6 + i]
            st = kinematic_state(geom, q, dq, kin, p, jac, jdot, SING_TOL)
            if st != 0:
                return st, k
            if continuous:
                for i in range(3):
                    qd[i] = q_ref[ri, i]
                    dqd[i] = dq_ref[ri, i]
                    ddqd[i] = ddq_ref[ri, i]
                # controller's model and plant share the kinematics (same geometry)
                if frozen:
                    control_law(
                        kind, gains, ts, q, dq, qd, dqd, ddqd, z, fm, fc, fg, tau_stage, zdot,
                        s_stage
                    )
                else:
                    terms_from_kinematics(cparams, rf, q, dq, u, w, jac, jdot, m0, c0, g0)
                    control_law(
                        kind, gains, ts, q, dq, qd, dqd, ddqd, z, m0, c0, g0, tau_stage, zdot,
                        s_stage
                    )
                _saturate(tau_stage, tlim)
                for i in range(nz):
                    kbuf[stg, 6 + i] = zdot[i]
                if stg == 0:
                    for i in range(3):
                        tau[i] = tau_stage[i]
                        s[i] = s_stage[i]
            else:
                for i in range(3):
                    tau_stage[i] = tau[i]
                for i in range(nz):
                    kbuf[stg, 6 + i] = 0.0
            extra = payload_mass(run, ts)
            for i in range(N_PARAMS):
                pp[i] = pparams[i]
            pp[P_K_BB] += extra
            pp[P_MG_PLATFORM] += extra
            terms_from_kinematics(pp, rf, q, dq, u, w, jac, jdot, m, c, g)
            disturbance(dist, ts, td)
            if has_friction:
                friction_torque(fric, q, dq, fr)
                for i in range(3):
                    td[i] -= fr[i]
            for i in range(3):
                rhs[i] = (
                    tau_stage[i]
                    + td[i]
                    - g[i]
                    - (c[i, 0] * dq[0] + c[i, 1] * dq[1] + c[i, 2] * dq[2])
                )
            if not _solve_spd(m, rhs, acc):
                return DIVERGED, k
            for i in range(3):
                kbuf[stg, i] = dq[i]
                kbuf[stg, 3 + i] = acc[i]
            if stg == 0:
                for i in range(3):
                    out_tau[k, i] = tau[i]
                    out_s[k, i] = s[i]
                    out_p[k, i] = p[i]
                if k == n_steps:
                    break
        if k == n_steps:
            break
        for i in range(n):
            x[i] += h / 6.0 * (kbuf[0, i] + 2.0 * kbuf[1, i] + 2.0 * kbuf[2, i] + kbuf[3, i])
        if not _finite(x):
            return DIVERGED, k + 1
        for i in range(n):
            out_x[k + 1, i] = x[i]
    return 0, n_steps


@njit_parallel
def run_batch(
    geom, pparams, cparams, frozen, fixed, kind, gains, nz, tlim, run, dist, x0, h, n_steps,
    mode, ratio, q_ref, dq_ref, ddq_ref, out_x, out_tau, out_s, out_p, status, last_step
):
    """``run_one`` for a batch, in parallel over its first axis.

    Per-run inputs carry a leading batch axis: pparams, cparams (B, N_PARAMS), gains (B, G),
    run (B, N_RUN), dist (B, 3, K, 3), x0 (B, 6 + nz); outputs likewise.
    """
    for b in prange(pparams.shape[0]):
        st, last = run_one(
            geom, pparams[b], cparams[b], frozen, fixed, kind, gains[b], nz, tlim, run[b],
            dist[b], x0[b], h, n_steps, mode, ratio, q_ref, dq_ref, ddq_ref, out_x[b],
            out_tau[b], out_s[b], out_p[b]
        )
        status[b] = st
        last_step[b] = last
