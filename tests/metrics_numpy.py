"""The metrics of docs/metrics.md written again in NumPy, an independent form to check
the compiled pass of ``deltarobot._metric_kernels`` against (it was the package's own
implementation before that pass)."""

import numpy as np


def rms(x, axis=0):
    return np.sqrt(np.mean(np.square(x), axis=axis))


def convergence_time(t, error, tol):
    outside = np.any(np.abs(error) >= tol, axis=1)
    if not outside.any():
        return float(t[0])
    last = int(np.flatnonzero(outside)[-1])
    return float(t[last + 1]) if last + 1 < t.size else float("inf")


def chattering_index(t, tau):
    duration = t[-1] - t[0]
    if duration <= 0:
        return 0.0
    return float(np.mean(np.sum(np.abs(np.diff(tau, axis=0)), axis=0)) / duration)


def control_energy(t, tau, dq):
    power = np.sum(np.abs(tau * dq), axis=1)
    return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))


def compute(t, q, q_ref, dq, tau, p, p_ref, t_steady, tol):
    """The metrics as a dict of the ``Metrics`` field names."""
    steady = t >= t_steady - 1e-12
    e = q - q_ref
    ep = p - p_ref
    return {
        "rms_joint_error_rad": rms(e[steady]).tolist(),
        "rms_xyz_error_m": rms(ep[steady]).tolist(),
        "max_joint_error_rad": np.max(np.abs(e[steady]), axis=0).tolist(),
        "max_xyz_error_m": np.max(np.abs(ep[steady]), axis=0).tolist(),
        "convergence_time_s": convergence_time(t, e, tol),
        "peak_torque_Nm": np.max(np.abs(tau), axis=0).tolist(),
        "peak_steady_torque_Nm": np.max(np.abs(tau[steady]), axis=0).tolist(),
        "rms_torque_Nm": rms(tau).tolist(),
        "chattering_Nm_per_s": chattering_index(t[steady], tau[steady]),
        "control_energy_J": control_energy(t, tau, dq),
    }
