"""The compiled simulation loop and the kernels every path of the loop shares.

Each kernel takes the run's :class:`~deltarobot.sim.records.LoopSpec` and its
:class:`~deltarobot.sim.records.Scratch`; the paths differ only in what they drive:

* :func:`run_one` / :func:`run_batch`: the whole loop in one kernel (built-in
  controller, analytic plant), a batch in parallel over its runs;
* the generic path (:mod:`deltarobot.sim._generic`) calls :func:`measure`,
  :func:`plant_acceleration` and the kinematics from Python around a Python controller;
* the stepping path (:mod:`deltarobot.sim._stepping`) calls :func:`measure` and
  :func:`controller_step` around MuJoCo.

Time grid: ``N`` steps of ``h``. References come precomputed on the half-step grid,
index ``2k`` at ``t_k`` and ``2k + 1`` at ``t_k + h/2`` (arrays ``(2N + 1, 3)``), so the
loop never calls inverse kinematics; disturbances, payload and sensor noise are
evaluated in the loop from a few parameters, so that a batch of thousands of runs
needs no per-run time series as input.

The controller runs in one of two ways, both as the thesis needs them:

* continuous: the control law and its internal-state derivative are evaluated at
  every RK4 stage and the states ``z`` are integrated with the plant (what Simulink's
  ode4 does with continuous blocks);
* sampled: the law is evaluated every ``ratio`` steps on the (optionally noisy,
  quantised, delayed) measurement, the torque is held (zero-order hold) and ``z`` is
  advanced by forward Euler over the control period, as a digital drive does.

The loop returns a status (0 ok, a kinematics status of ``_kinematics_kernels``, or
``DIVERGED`` for a non-finite or runaway state) and the step at which it stopped.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit, njit_kernel, njit_parallel, prange
from .._kinematics_kernels import kinematic_state
from ..control._kernels import control_law
from ..dynamics._kernels import N_PARAMS, P_K_BB, P_MG_PLATFORM, model_terms, terms_from_kinematics
from ..dynamics.friction import N_FRICTION_PARAMS, friction_torque
from ..kinematics import DIRECT_SINGULARITY_TOL
from .records import (
    DIVERGED,
    MAX_RATE,
    R_DELAY,
    R_FRICTION,
    R_NOISE_DQ,
    R_NOISE_Q,
    R_PAYLOAD_DUTY,
    R_PAYLOAD_MASS,
    R_PAYLOAD_PERIOD,
    R_PAYLOAD_PHASE,
    R_QUANTUM,
    R_SEED,
    LoopSpec,
    Outputs,
    new_scratch,
)

SING_TOL = DIRECT_SINGULARITY_TOL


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
def finite_state(x):
    """Whether ``[q, q̇, z]`` is finite with every joint rate below ``MAX_RATE``."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    for i in range(3, 6):
        if abs(x[i]) > MAX_RATE:
            return False
    return True


@njit
def seed_noise(spec):
    """Seed the sensor noise of the run (numba's generator is per thread, so this is
    reproducible inside ``prange``); a run without noise draws nothing."""
    run = spec.run
    if run[R_NOISE_Q] > 0.0 or run[R_NOISE_DQ] > 0.0:
        np.random.seed(int(run[R_SEED]))  # noqa: NPY002


@njit_kernel
def measure(spec, w, k, x):
    """The sensor chain at control sample ``k // ratio``: the noisy, quantised reading of
    the true ``x[0:6] = [q, q̇]`` is stored, and the reading ``delay`` samples old (the
    first one before that) is loaded into ``w.q``, ``w.dq``."""
    run = spec.run
    j = k // spec.ratio
    noise_q = run[R_NOISE_Q]
    noise_dq = run[R_NOISE_DQ]
    noisy = noise_q > 0.0 or noise_dq > 0.0
    quantum = run[R_QUANTUM]
    for i in range(3):
        qm = x[i]
        dqm = x[3 + i]
        if noisy:
            qm += noise_q * np.random.standard_normal()  # noqa: NPY002
            dqm += noise_dq * np.random.standard_normal()  # noqa: NPY002
        if quantum > 0.0:
            qm = quantum * math.floor(qm / quantum + 0.5)
        w.meas[j, i] = qm
        w.meas[j, 3 + i] = dqm
    delay = int(run[R_DELAY])
    jd = j - delay if j >= delay else 0
    for i in range(3):
        w.q[i] = w.meas[jd, i]
        w.dq[i] = w.meas[jd, 3 + i]


@njit_kernel
def _load_reference(spec, w, ri):
    for i in range(3):
        w.qd[i] = spec.q_ref[ri, i]
        w.dqd[i] = spec.dq_ref[ri, i]
        w.ddqd[i] = spec.ddq_ref[ri, i]


@njit_kernel
def _law(spec, w, t, ri, measured, tau, s):
    """The control law at ``w.q``, ``w.dq``, ``w.z`` and the reference of half-step index
    ``ri``, saturated, into ``tau``, ``w.zdot``, ``s``; returns a status. The controller's
    model (unless frozen) takes its kinematics at a ``measured`` state itself, or else
    shares the plant's already in ``w`` (same geometry, same state: an RK4 stage)."""
    _load_reference(spec, w, ri)
    m0, c0, g0 = w.fm, w.fc, w.fg
    if not spec.frozen:
        m0, c0, g0 = w.m0, w.c0, w.g0
        if measured:
            st = model_terms(
                spec.geom, spec.model_params, w.q, w.dq, w.kin, w.p, w.jac, w.jdot, m0, c0, g0,
                SING_TOL,
            )  # fmt: skip
            if st != 0:
                return st
        else:
            terms_from_kinematics(
                spec.model_params, spec.geom[2], w.q, w.dq, w.u, w.w, w.jac, w.jdot, m0, c0, g0
            )
    control_law(
        spec.kind, spec.gains, t, w.q, w.dq, w.qd, w.dqd, w.ddqd, w.z, m0, c0, g0, tau, w.zdot, s
    )
    _saturate(tau, spec.torque_limit)
    return 0


@njit_kernel
def controller_step(spec, w, t, ri):
    """The sampled law at the measured state ``w.q``, ``w.dq``, ``w.z`` into ``w.tau``,
    ``w.zdot``, ``w.s`` (see :func:`_law`); returns a status."""
    return _law(spec, w, t, ri, True, w.tau, w.s)


@njit_kernel
def plant_acceleration(spec, w, t):
    """``w.acc`` = the plant's θ̈ at ``(w.q, w.dq)`` under ``w.tau_stage`` at time ``t``:
    payload, disturbance and friction included, from the kinematics already in ``w``.
    Returns False when the mass matrix is not positive definite."""
    extra = payload_mass(spec.run, t)
    for i in range(N_PARAMS):
        w.pp[i] = spec.plant_params[i]
    w.pp[P_K_BB] += extra
    w.pp[P_MG_PLATFORM] += extra
    terms_from_kinematics(w.pp, spec.geom[2], w.q, w.dq, w.u, w.w, w.jac, w.jdot, w.m, w.c, w.g)
    disturbance(spec.dist, t, w.td)
    fric = spec.run[R_FRICTION : R_FRICTION + N_FRICTION_PARAMS]
    for i in range(N_FRICTION_PARAMS):
        if fric[i] != 0.0:
            friction_torque(fric, w.q, w.dq, w.fr)
            for j in range(3):
                w.td[j] -= w.fr[j]
            break
    c, dq = w.c, w.dq
    for i in range(3):
        w.rhs[i] = (
            w.tau_stage[i]
            + w.td[i]
            - w.g[i]
            - (c[i, 0] * dq[0] + c[i, 1] * dq[1] + c[i, 2] * dq[2])
        )
    return _solve_spd(w.m, w.rhs, w.acc)


@njit
def run_one(spec, out):
    """Simulate one closed loop into ``out`` (:class:`Outputs`); returns
    ``(status, last_good_step)``."""
    w = new_scratch(spec)
    h = spec.h
    n_steps = spec.n_steps
    ratio = spec.ratio
    nz = spec.nz
    n = 6 + nz
    # the arrays of the hot loop as locals: taking a field of a record inside the loop
    # costs a reference count each time in a kernel with numba's runtime
    x, xt, kbuf = w.x, w.xt, w.kbuf
    q, dq, z, zdot, acc, p = w.q, w.dq, w.z, w.zdot, w.acc, w.p
    tau, s, tau_stage, s_stage = w.tau, w.s, w.tau_stage, w.s_stage
    out_x, out_tau, out_s, out_p = out.x, out.tau, out.s, out.p
    geom, kin, jac, jdot = spec.geom, w.kin, w.jac, w.jdot
    seed_noise(spec)
    stage_dt = (0.0, 0.5 * h, 0.5 * h, h)
    stage_ref = (0, 1, 1, 2)
    out_x[0, :] = x
    for k in range(n_steps + 1):
        t = k * h
        if spec.sampled and k % ratio == 0:
            measure(spec, w, k, x)
            for i in range(nz):
                z[i] = x[6 + i]
            st = controller_step(spec, w, t, 2 * k)
            if st != 0:
                return st, k
            for i in range(nz):
                x[6 + i] += ratio * h * zdot[i]
        # the four RK4 stages, written out here: a stage is a few calls of kernels
        for stg in range(4):
            ts = t + stage_dt[stg]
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
            if spec.sampled:
                for i in range(3):
                    tau_stage[i] = tau[i]
                for i in range(nz):
                    kbuf[stg, 6 + i] = 0.0
            else:
                _law(spec, w, ts, 2 * k + stage_ref[stg], False, tau_stage, s_stage)
                for i in range(nz):
                    kbuf[stg, 6 + i] = zdot[i]
                if stg == 0:
                    for i in range(3):
                        tau[i] = tau_stage[i]
                        s[i] = s_stage[i]
            if not plant_acceleration(spec, w, ts):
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
        for i in range(n):
            out_x[k + 1, i] = x[i]
        if not finite_state(x):
            return DIVERGED, k + 1
    return 0, n_steps


@njit
def run_of(batch, b):
    """Run ``b`` of a batch record: its own row of every per-run field."""
    return LoopSpec(
        batch.geom, batch.plant_params[b], batch.model_params[b], batch.frozen, batch.fixed,
        batch.kind, batch.gains[b], batch.nz, batch.torque_limit, batch.run[b], batch.dist[b],
        batch.x0[b], batch.h, batch.n_steps, batch.sampled, batch.ratio, batch.q_ref,
        batch.dq_ref, batch.ddq_ref,
    )  # fmt: skip


@njit_parallel
def run_batch(batch, out, status, last_step):
    """:func:`run_one` for every run of ``batch`` (per-run fields with a leading run
    axis, see ``records.PER_RUN``), in parallel; ``out`` likewise, status and last step
    (B,) int64."""
    for b in prange(batch.x0.shape[0]):
        st, last = run_one(run_of(batch, b), Outputs(out.x[b], out.tau[b], out.s[b], out.p[b]))
        status[b] = st
        last_step[b] = last
