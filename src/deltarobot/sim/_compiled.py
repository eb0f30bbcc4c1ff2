"""The compiled simulation loop and the kernels every path of the loop shares.

Each kernel takes the run's :class:`~deltarobot.sim.records.LoopSpec` and its
:class:`~deltarobot.sim.records.Scratch`; the paths differ only in what they drive:

* :func:`run_one`: the whole loop in one kernel (built-in controller, analytic plant);
  a batch (``deltarobot.studies.batch``) calls it, or ``_drive_loop.run_drive``, once
  per run on as many threads as numba has, and :func:`summarise` after each run;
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

from typing import Any

from .._jit import njit, njit_kernel
from .._kinematics_kernels import kinematic_state
from .._metric_kernels import metric_vector
from ._drive_loop import run_drive
from ._stages import (
    SING_TOL,
    _law,
    controller_step,
    finite_state,
    measure,
    plant_acceleration,
    seed_noise,
)
from .records import DIVERGED, LoopSpec, has_drive, new_scratch


@njit
def run_one(spec, out):
    """Simulate one closed loop in torque mode into ``out`` (:class:`Outputs`); returns
    ``(status, last_good_step)``. (``_drive_loop.run_drive`` runs a loop with its drive
    chain: a kernel of its own, compiled only when a drive is used.)"""
    seed_noise(spec)
    return _torque_mode_loop(spec, new_scratch(spec), out)


@njit_kernel
def _torque_mode_loop(spec, w, out):
    """The loop of :func:`run_one` over its allocated work arrays: a kernel without
    numba's runtime, so that reading the records' fields costs no reference counts."""
    h = spec.h
    n_steps = spec.n_steps
    ratio = spec.ratio
    nz = spec.nz
    n = 6 + nz
    x, xt, kbuf = w.x, w.xt, w.kbuf
    q, dq, z, zdot, acc, p = w.q, w.dq, w.z, w.zdot, w.acc, w.p
    tau, s, tau_stage, s_stage = w.tau, w.s, w.tau_stage, w.s_stage
    out_x, out_tau, out_s, out_p = out.x, out.tau, out.s, out.p
    geom, kin, jac, jdot = spec.geom, w.kin, w.jac, w.jdot
    stage_dt = (0.0, 0.5 * h, 0.5 * h, h)
    stage_ref = (0, 1, 1, 2)
    for i in range(n):
        out_x[0, i] = x[i]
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
                st = _law(spec, w, ts, 2 * k + stage_ref[stg], False, tau_stage, s_stage)
                if st != 0:
                    return st, k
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
def summarise(spec, out, grid, sums, b, status, last_step):
    """Row ``b`` of ``sums`` (:class:`Summaries`) from one run's ``out``: its status, the
    state at its last good step, the drive's statistics and end currents, and, when it
    finished, its metric vector (``grid``: :class:`MetricGrid`). It releases the GIL, as
    the loops do, so that a batch's threads run it side by side."""
    sums.status[b] = status
    sums.last_step[b] = last_step
    sums.x_last[b, :] = out.x[min(last_step, spec.n_steps)]
    sums.stats[b] = out.stats
    sums.current_ends[b, 0] = out.i[0]
    sums.current_ends[b, 1] = out.i[out.i.shape[0] - 1]
    if status == 0:
        metric_vector(
            grid.t, out.x[:, 0:3], spec.q_ref[::2], out.x[:, 3:6], out.tau, out.p, grid.p_ref,
            grid.t_steady, grid.tol, sums.metrics[b],
        )  # fmt: skip


def loop_kernel(spec: LoopSpec) -> Any:
    """The compiled loop for one run of ``spec``: with its drive chain or in torque mode."""
    return run_drive if has_drive(spec) else run_one
