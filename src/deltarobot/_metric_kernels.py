"""The compiled metrics of a run: one pass over its time series into a metric vector.

:func:`metric_vector` is what :func:`deltarobot.metrics.compute` calls, and what the batch
engine calls inside its parallel loop right after each run, so that a study keeps no
time series; the definitions are in :mod:`deltarobot.metrics` (and docs/metrics.md).
Sums run in sample order, so results differ from NumPy's pairwise sums by rounding
(relative 1e-14 over 10,000 samples).
"""

from __future__ import annotations

import math

from ._jit import njit_kernel
from ._layout import Layout

#: the metric vector (``Metrics`` has one field for each entry, same names)
METRICS = Layout(
    "metrics",
    """
    rms_joint_error_rad[3]   | rad   | RMS joint error over the steady window
    rms_xyz_error_m[3]       | m     | RMS end-effector error per axis over the steady window
    max_joint_error_rad[3]   | rad   | largest joint error over the steady window
    max_xyz_error_m[3]       | m     | largest end-effector error per axis over the steady window
    convergence_time_s       | s     | earliest time after which every joint error stays below tol
    peak_torque_Nm[3]        | N m   | largest torque over the whole run
    peak_steady_torque_Nm[3] | N m   | largest torque over the steady window
    rms_torque_Nm[3]         | N m   | RMS torque over the whole run
    chattering_Nm_per_s      | N m/s | mean over joints of the total variation of τ per second
    control_energy_J         | J     | ∫ Σ abs(τ_i θ̇_i) dt over the whole run
    """,
)
(M_RMS_JOINT, M_RMS_XYZ, M_MAX_JOINT, M_MAX_XYZ, M_CONVERGENCE, M_PEAK_TORQUE,
 M_PEAK_STEADY, M_RMS_TORQUE, M_CHATTERING, M_ENERGY) = METRICS.indices(*METRICS.names)  # fmt: skip
N_METRICS = METRICS.size

#: the steady window starts this much before ``t_steady`` (rounding of the time grid)
STEADY_SLACK = 1e-12


@njit_kernel
def steady_start(t, t_steady):
    """Index of the first sample of the steady window ``t >= t_steady`` (``len(t)`` if none)."""
    for k in range(t.shape[0]):
        if t[k] >= t_steady - STEADY_SLACK:
            return k
    return t.shape[0]


@njit_kernel
def _larger(a, b):
    """``max(a, b)`` that keeps a NaN, as NumPy's ``max`` does."""
    if a != a or a >= b:
        return a
    return b


@njit_kernel
def metric_vector(t, q, q_ref, dq, tau, p, p_ref, t_steady, tol, out):
    """The metrics of one run into ``out`` (N_METRICS,), layout :data:`METRICS`.

    Parameters
    ----------
    t : (N,) sample times [s], increasing, with at least two at ``t >= t_steady``;
    q, q_ref, dq : (N, 3) joint angles, their reference [rad] and rates [rad/s];
    tau : (N, 3) joint torques [N m]; p, p_ref : (N, 3) platform position and reference [m];
    t_steady : start of the steady window [s]; tol : convergence tolerance [rad].
    """
    n = t.shape[0]
    k0 = steady_start(t, t_steady)
    for i in range(N_METRICS):
        out[i] = 0.0
    last_outside = -1
    energy = 0.0
    power_before = 0.0
    for k in range(n):
        power = 0.0
        outside = False
        steady = k >= k0
        for j in range(3):
            e = q[k, j] - q_ref[k, j]
            ae = abs(e)
            if ae >= tol:
                outside = True
            torque = tau[k, j]
            at = abs(torque)
            out[M_PEAK_TORQUE + j] = _larger(at, out[M_PEAK_TORQUE + j])
            out[M_RMS_TORQUE + j] += torque * torque
            power += abs(torque * dq[k, j])
            if steady:
                ep = p[k, j] - p_ref[k, j]
                out[M_RMS_JOINT + j] += e * e
                out[M_RMS_XYZ + j] += ep * ep
                out[M_MAX_JOINT + j] = _larger(ae, out[M_MAX_JOINT + j])
                out[M_MAX_XYZ + j] = _larger(abs(ep), out[M_MAX_XYZ + j])
                out[M_PEAK_STEADY + j] = _larger(at, out[M_PEAK_STEADY + j])
                if k > k0:
                    out[M_CHATTERING] += abs(torque - tau[k - 1, j])
        if outside:
            last_outside = k
        if k > 0:
            energy += 0.5 * (power + power_before) * (t[k] - t[k - 1])
        power_before = power
    n_steady = n - k0
    for j in range(3):
        out[M_RMS_JOINT + j] = math.sqrt(out[M_RMS_JOINT + j] / n_steady)
        out[M_RMS_XYZ + j] = math.sqrt(out[M_RMS_XYZ + j] / n_steady)
        out[M_RMS_TORQUE + j] = math.sqrt(out[M_RMS_TORQUE + j] / n)
    duration = t[n - 1] - t[k0]
    out[M_CHATTERING] = out[M_CHATTERING] / 3.0 / duration if duration > 0.0 else 0.0
    out[M_ENERGY] = energy
    if last_outside < 0:
        out[M_CONVERGENCE] = t[0]
    elif last_outside + 1 < n:
        out[M_CONVERGENCE] = t[last_outside + 1]
    else:
        out[M_CONVERGENCE] = math.inf
