"""The compiled loop with the drive chain in it (docs/drive.md).

Per joint the drive adds the motor angle and rate on the link side (``q_m``, ``ω``) and
the winding current ``i``. The position controller is sampled every ``ratio`` steps on
what a drive measures: the motor encoder's quantised ``q_m`` and the low-pass filtered
difference of those angles as the rate (with ``encoder_counts = 0``, the exact motor
angle and rate), then the sensor chain's noise and delay. Its
torque command becomes a current command. Between samples the plant advances in
``spec.substeps`` substeps per step; in each, the current follows its closed loop
exactly (first order, or the R-L circuit at the bus voltage) at the motor speed of the
substep's start, and the link and motor mechanics (gear compliance, backlash,
efficiency) take one RK4 step with the current of each stage. The current and the
energies are integrated exactly over each substep for the exponential current, with the
motor speed taken linear across it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._jit import njit, njit_kernel
from .._kinematics_kernels import kinematic_state
from ..drive._kernels import (
    D_BACKLASH,
    D_EFFICIENCY,
    D_ENCODER_COUNTS,
    D_INDUCTANCE,
    D_KE,
    D_KT,
    D_NOTCH_FREQUENCY,
    D_RATIO,
    D_RESISTANCE,
    D_STIFFNESS,
    D_VELOCITY_FILTER,
    N_PIECE,
    P_A1,
    P_A2,
    P_LAM1,
    P_LAM2,
    P_T1,
    P_U1,
    P_U2,
    current_command,
    current_pieces,
    gear_torque,
    motor_acceleration,
    notch_step,
    piece_current,
    segment_integrals,
    start_voltage,
)
from ._stages import (
    SING_TOL,
    controller_step,
    finite_state,
    measure,
    plant_acceleration,
    seed_noise,
)
from .records import (
    DIVERGED,
    R_GEAR_COMPENSATION,
    R_GEAR_SIDE_TORQUE,
    S_COPPER,
    S_CURRENT_SQUARED,
    S_ELECTRICAL,
    S_PEAK_CURRENT,
    S_SHAFT,
    FloatArray,
    new_scratch,
)

#: the stage times of RK4 as fractions of the (sub)step
STAGE_FRACTION = (0.0, 0.5, 0.5, 1.0)


@njit_kernel
def _account_piece(d, a, lam, u_bus, i0, t0, dt, w0, slope, stats):
    """Add one exponential piece of the current (from ``i0`` at ``t0`` for ``dt`` into
    the substep) to ``stats`` (one joint), exactly, with the motor speed ``w0 + slope t``:
    copper ``∫ R i²``, shaft work ``∫ k_t N ω i``, electrical ``∫ u i`` (``u = ±voltage``
    where the bus limits it, else ``R i + L di/dt + k_e N ω``). Returns the end current."""
    if dt <= 0.0:
        return i0
    integral, moment, squares = segment_integrals(a, lam, i0, dt)
    speed_current = (w0 + slope * t0) * integral + slope * moment
    i1 = a + (i0 - a) * math.exp(-lam * dt)
    n = d[D_RATIO]
    copper = d[D_RESISTANCE] * squares
    stats[S_CURRENT_SQUARED] += squares
    stats[S_COPPER] += copper
    stats[S_SHAFT] += d[D_KT] * n * speed_current
    if math.isnan(u_bus):
        magnetic = 0.5 * d[D_INDUCTANCE] * (i1 * i1 - i0 * i0)
        stats[S_ELECTRICAL] += copper + magnetic + d[D_KE] * n * speed_current
    else:
        stats[S_ELECTRICAL] += u_bus * integral
    stats[S_PEAK_CURRENT] = max(stats[S_PEAK_CURRENT], abs(i0), abs(i1))
    return i1


@njit_kernel
def _account(d, pieces, i0, w0, w1, h, stats):
    """:func:`_account_piece` for both pieces of a substep's current (``current_pieces``),
    the motor speed linear from ``w0`` to ``w1``."""
    slope = (w1 - w0) / h
    t1 = pieces[P_T1]
    a1, lam1, u1 = pieces[P_A1], pieces[P_LAM1], pieces[P_U1]
    i1 = _account_piece(d, a1, lam1, u1, i0, 0.0, t1, w0, slope, stats)
    a2, lam2, u2 = pieces[P_A2], pieces[P_LAM2], pieces[P_U2]
    _account_piece(d, a2, lam2, u2, i1, t1, h - t1, w0, slope, stats)


class DriveState(NamedTuple):
    """The drive's state and work arrays over one run (:func:`new_drive_state`)."""

    xd: FloatArray  # (9,) [q_m, ω, i] per joint
    i_cmd: FloatArray  # (3,) current command [A]
    last_angle: FloatArray  # (3,) the encoder's previous reading [rad]
    rate: FloatArray  # (3,) the rate estimate [rad/s]
    reading: FloatArray  # (6,) what the drive measures
    y: FloatArray  # (12,) [q, q̇, q_m, ω] over a substep
    yt: FloatArray
    kb: FloatArray  # (4, 12) RK4 slopes
    pieces: FloatArray  # (3, N_PIECE) each joint's current over a substep
    i_start: FloatArray
    i_end: FloatArray
    i_stage: FloatArray
    tau_gear: FloatArray
    notch: FloatArray  # (3, 3) each joint's notch filter [s1, s2, started]


@njit
def new_drive_state(spec):
    """The :class:`DriveState` of ``spec`` at the start (the encoder read once)."""
    xd = spec.xd0.copy()
    last_angle = np.empty(3)
    quantum = _encoder_quantum(spec.drive)
    for j in range(3):
        last_angle[j] = quantum * math.floor(xd[j] / quantum + 0.5) if quantum > 0.0 else xd[j]
    z3 = np.zeros(3)
    return DriveState(
        xd, z3.copy(), last_angle, z3.copy(), np.zeros(6), np.zeros(12), np.zeros(12),
        np.zeros((4, 12)), np.zeros((3, N_PIECE)), z3.copy(), z3.copy(), z3.copy(), z3.copy(),
        np.zeros((3, 3)),
    )  # fmt: skip


@njit_kernel
def _encoder_quantum(d):
    counts = d[D_ENCODER_COUNTS]
    return 2.0 * math.pi / (counts * d[D_RATIO]) if counts > 0.0 else 0.0


@njit_kernel
def _current_substep(d, ds, hs, k, sub, out):
    """Each joint's current over the coming substep (``ds.pieces``, from ``ds.i_start`` to
    ``ds.i_end``); the winding voltage of step ``k`` logged at its first substep."""
    xd = ds.xd
    for j in range(3):
        i0 = xd[6 + j]
        ds.i_start[j] = i0
        current_pieces(d, i0, ds.i_cmd[j], xd[3 + j], hs, ds.pieces[j])
        ds.i_end[j] = piece_current(ds.pieces[j], i0, hs)
        if sub == 0:
            out.u[k, j] = start_voltage(d, ds.pieces[j], i0, ds.i_cmd[j], xd[3 + j])


@njit_kernel
def drive_measure(spec, w, ds, k):
    """What the drive measures at control sample ``k // ratio`` into ``w.q``, ``w.dq``:
    the motor encoder and the low-pass filtered difference of its angles (the exact motor
    angle and rate with ``encoder_counts = 0``), less the expected gear deflection under
    the held command ``w.tau`` when the controller compensates it, through the sensor
    chain's noise and delay."""
    d = spec.drive
    quantum = _encoder_quantum(d)
    period = spec.ratio * spec.h
    f_v = d[D_VELOCITY_FILTER]
    alpha = 1.0 - math.exp(-2.0 * math.pi * f_v * period) if f_v > 0.0 else 1.0
    xd = ds.xd
    for j in range(3):
        if quantum > 0.0:
            angle = quantum * math.floor(xd[j] / quantum + 0.5)
            ds.rate[j] += alpha * ((angle - ds.last_angle[j]) / period - ds.rate[j])
            ds.last_angle[j] = angle
            ds.reading[j] = angle
            ds.reading[3 + j] = ds.rate[j]
        else:  # an ideal sensor on the motor: its exact angle and rate
            ds.reading[j] = xd[j]
            ds.reading[3 + j] = xd[3 + j]
        if spec.run[R_GEAR_COMPENSATION] != 0.0:
            # before the first command: the torque the gear holds at the start
            held = w.tau[j] if k > 0 else d[D_EFFICIENCY] * d[D_RATIO] * d[D_KT] * spec.xd0[6 + j]
            ds.reading[j] -= gear_deflection(d, held, spec.run[R_GEAR_SIDE_TORQUE])
    measure(spec, w, k, ds.reading)


@njit_kernel
def gear_deflection(d, tau, side):
    """The gear's deflection ``q_m - q`` [rad] that the controller expects under its own
    torque command ``tau`` [N m]: the wind-up ``τ/k`` and half the play on the loaded
    side, ``(b/2) tanh(τ/τ_s)`` with ``τ_s = side`` [N m] (``gear_side_torque``: over
    about ``±τ_s`` of zero torque the side is taken as uncertain)."""
    return tau / d[D_STIFFNESS] + 0.5 * d[D_BACKLASH] * math.tanh(tau / side)


@njit
def gear_deflections(d, held, side):
    """:func:`gear_deflection` of each torque of ``held`` (M, 3) [N m]: (M, 3) [rad], the
    loop's own arithmetic, so that a log rebuilt from a run reads what the loop read."""
    out = np.empty_like(held)
    for i in range(held.shape[0]):
        for j in range(held.shape[1]):
            out[i, j] = gear_deflection(d, held[i, j], side)
    return out


@njit_kernel
def drive_command(spec, w, ds):
    """The current command of each joint from the held torque command ``w.tau``, through
    the drive's notch filter when it has one."""
    d = spec.drive
    notch = d[D_NOTCH_FREQUENCY] > 0.0
    for j in range(3):
        tau = w.tau[j]
        if notch:
            tau = notch_step(d, spec.ratio * spec.h, ds.notch[j], tau)
        ds.i_cmd[j] = current_command(d, tau)


@njit_kernel
def drive_advance(spec, w, ds, x, k, out):
    """Log step ``k`` (torque command, sliding variable, motor angle, current, voltage,
    platform) and, before the last step, advance the link ``x[0:6]`` and the drive over
    one loop step in ``spec.substeps`` substeps. Returns a loop status."""
    d = spec.drive
    n_sub = spec.substeps
    hs = spec.h / n_sub
    t = k * spec.h
    xd, y, yt, kb, pieces = ds.xd, ds.y, ds.yt, ds.kb, ds.pieces
    q, dq, acc = w.q, w.dq, w.acc
    last = k == spec.n_steps
    for j in range(3):
        out.tau[k, j] = w.tau[j]
        out.s[k, j] = w.s[j]
        out.qm[k, j] = xd[j]
        out.i[k, j] = xd[6 + j]
    for i in range(6):
        y[i] = x[i]
        y[6 + i] = xd[i]
    for sub in range(n_sub):
        _current_substep(d, ds, hs, k, sub, out)
        for stg in range(4):
            c = STAGE_FRACTION[stg] * hs
            for i in range(12):
                yt[i] = y[i] if stg == 0 else y[i] + c * kb[stg - 1, i]
            for j in range(3):
                q[j] = yt[j]
                dq[j] = yt[3 + j]
            st = kinematic_state(spec.geom, q, dq, w.kin, w.p, w.jac, w.jdot, SING_TOL)
            if st != 0:
                return st
            if sub == 0 and stg == 0:
                for j in range(3):
                    out.p[k, j] = w.p[j]
                if last:
                    return 0
            for j in range(3):
                ds.i_stage[j] = piece_current(pieces[j], ds.i_start[j], c)
                ds.tau_gear[j] = gear_torque(d, yt[j], yt[3 + j], yt[6 + j], yt[9 + j])
                w.tau_stage[j] = ds.tau_gear[j]
            if not plant_acceleration(spec, w, t + sub * hs + c):
                return DIVERGED
            for j in range(3):
                kb[stg, j] = yt[3 + j]
                kb[stg, 3 + j] = acc[j]
                kb[stg, 6 + j] = yt[9 + j]
                kb[stg, 9 + j] = motor_acceleration(d, ds.i_stage[j], yt[9 + j], ds.tau_gear[j])
        for i in range(12):
            y[i] += hs / 6.0 * (kb[0, i] + 2.0 * kb[1, i] + 2.0 * kb[2, i] + kb[3, i])
        for j in range(3):
            _account(d, pieces[j], ds.i_start[j], xd[3 + j], y[9 + j], hs, out.stats[j])
            xd[6 + j] = ds.i_end[j]
        for i in range(6):
            xd[i] = y[6 + i]
    for i in range(6):
        x[i] = y[i]
    return 0 if finite_state(xd) else DIVERGED


@njit_kernel
def drive_motor_step(spec, ds, q, dq, k, out):
    """For a stepping plant: log step ``k`` of the drive (motor angle, current, voltage)
    and advance the motor and the current over one step while the link moves on at its
    rate (``q + q̇ t``); ``ds.tau_gear`` gets the gear torque on the link, averaged over
    the step with the RK4 weights (the plant holds it over its step). Returns a status."""
    d = spec.drive
    n_sub = spec.substeps
    hs = spec.h / n_sub
    xd, y, yt, kb, pieces = ds.xd, ds.y, ds.yt, ds.kb, ds.pieces
    for j in range(3):
        out.qm[k, j] = xd[j]
        out.i[k, j] = xd[6 + j]
        ds.tau_gear[j] = 0.0
    for sub in range(n_sub):
        _current_substep(d, ds, hs, k, sub, out)
        if k == spec.n_steps:
            return 0
        for i in range(6):
            y[i] = xd[i]
        for stg in range(4):
            c = STAGE_FRACTION[stg] * hs
            weight = (1.0 if stg in (0, 3) else 2.0) / (6.0 * n_sub)
            for i in range(6):
                yt[i] = y[i] if stg == 0 else y[i] + c * kb[stg - 1, i]
            for j in range(3):
                tl = sub * hs + c
                tau = gear_torque(d, q[j] + dq[j] * tl, dq[j], yt[j], yt[3 + j])
                ds.tau_gear[j] += weight * tau
                i_stage = piece_current(pieces[j], ds.i_start[j], c)
                kb[stg, j] = yt[3 + j]
                kb[stg, 3 + j] = motor_acceleration(d, i_stage, yt[3 + j], tau)
        for i in range(6):
            y[i] += hs / 6.0 * (kb[0, i] + 2.0 * kb[1, i] + 2.0 * kb[2, i] + kb[3, i])
        for j in range(3):
            _account(d, pieces[j], ds.i_start[j], xd[3 + j], y[3 + j], hs, out.stats[j])
            xd[6 + j] = ds.i_end[j]
        for i in range(6):
            xd[i] = y[i]
    return 0 if finite_state(xd) else DIVERGED


@njit
def run_drive(spec, out):
    """Simulate one closed loop with its drive chain into ``out``; returns
    ``(status, last_good_step)`` as :func:`~deltarobot.sim._compiled.run_one`."""
    w = new_scratch(spec)
    ds = new_drive_state(spec)
    h, n_steps, ratio, nz = spec.h, spec.n_steps, spec.ratio, spec.nz
    x = w.x
    seed_noise(spec)
    out.x[0, :] = x
    for k in range(n_steps + 1):
        if k % ratio == 0:
            drive_measure(spec, w, ds, k)
            for i in range(nz):
                w.z[i] = x[6 + i]
            st = controller_step(spec, w, k * h, 2 * k)
            if st != 0:
                return st, k
            for i in range(nz):
                x[6 + i] += ratio * h * w.zdot[i]
            drive_command(spec, w, ds)
        st = drive_advance(spec, w, ds, x, k, out)
        if st != 0:
            return st, k
        if k == n_steps:
            break
        for i in range(x.shape[0]):
            out.x[k + 1, i] = x[i]
        if not finite_state(x):
            return DIVERGED, k + 1
    return 0, n_steps


def drive_summary(drive: FloatArray, stats: FloatArray, current: FloatArray, substeps: int) -> dict:
    """The loop's drive integrals of one run as ``info["drive"]`` holds them (the input of
    :func:`deltarobot.metrics.with_drive`): ``drive`` (N_DRIVE,), ``stats`` (3, N_STATS),
    ``current`` (K, 3) [A], the logged current or just its first and last rows."""
    inductance = float(drive[D_INDUCTANCE])
    return {
        "peak_current_A": stats[:, S_PEAK_CURRENT].tolist(),
        "current_squared_A2s": stats[:, S_CURRENT_SQUARED].tolist(),
        "electrical_J": stats[:, S_ELECTRICAL].tolist(),
        "copper_J": stats[:, S_COPPER].tolist(),
        "shaft_J": stats[:, S_SHAFT].tolist(),
        "magnetic_change_J": float(0.5 * inductance * np.sum(current[-1] ** 2 - current[0] ** 2)),
        "substeps": int(substeps),
    }
