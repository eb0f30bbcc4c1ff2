"""The kernels every path of the loop shares: the disturbance, payload and sensor
chain, the control law at a sample or a stage, the plant's acceleration.

Each takes the run's :class:`~deltarobot.sim.records.LoopSpec` and its
:class:`~deltarobot.sim.records.Scratch`; the compiled loop calls them in one kernel,
the generic and stepping paths from Python.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit, njit_kernel
from ..control._law import control_law
from ..control._primitives import solve_spd
from ..dynamics._kernels import N_PARAMS, P_K_BB, P_MG_PLATFORM, model_terms, terms_from_kinematics
from ..dynamics.friction import N_FRICTION_PARAMS, friction_torque
from ..kinematics import DIRECT_SINGULARITY_TOL
from .records import (
    CONTROL_FAILED,
    MAX_RATE,
    R_ALIGN,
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
    reproducible on a batch's threads); a run without noise draws nothing."""
    run = spec.run
    if run[R_NOISE_Q] > 0.0 or run[R_NOISE_DQ] > 0.0:
        np.random.seed(int(run[R_SEED]))  # noqa: NPY002


@njit_kernel
def measure(spec, w, k, x):
    """The sensor chain at control sample ``k // ratio``: the noisy, quantised reading of
    the true ``x[0:6] = [q, q̇]`` is stored, and the reading ``delay`` samples old (the
    first one before that) is loaded into ``w.q``, ``w.dq``; with ``align`` on, shifted
    by the reference's motion since that reading was taken."""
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
    if run[R_ALIGN] != 0.0:  # the error assumed unchanged over the delay
        now = 2 * k
        then = 2 * jd * spec.ratio
        for i in range(3):
            w.q[i] += spec.q_ref[now, i] - spec.q_ref[then, i]
            w.dq[i] += spec.dq_ref[now, i] - spec.dq_ref[then, i]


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
    m0, c0, g0 = w.m0, w.c0, w.g0  # a frozen model's terms stay as new_scratch set them
    if not spec.frozen:
        if measured:
            st = model_terms(
                spec.geom, spec.model_params, w.q, w.dq, w.kin, w.p, w.jac, w.jdot, m0, c0, g0,
                SING_TOL,
            )  # fmt: skip
            if st != 0:
                return st
        else:
            terms_from_kinematics(
                spec.model_params, spec.geom[2], w.dq, w.u, w.w, w.jac, w.jdot, m0, c0, g0
            )
    period = spec.ratio * spec.h if spec.sampled else 0.0
    st = control_law(
        spec.kind, spec.gains, t, period, spec.torque_limit, w.q, w.dq, w.qd, w.dqd, w.ddqd,
        w.z, m0, c0, g0, tau, w.zdot, s,
    )  # fmt: skip
    return 0 if st == 0 else CONTROL_FAILED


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
    terms_from_kinematics(w.pp, spec.geom[2], w.dq, w.u, w.w, w.jac, w.jdot, w.m, w.c, w.g)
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
    return solve_spd(w.m, w.rhs, w.acc)
