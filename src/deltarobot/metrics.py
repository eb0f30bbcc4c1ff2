"""Tracking metrics, computed here and nowhere else.

Every metric is a pure function of time series; :func:`compute` gathers them for a
run in one compiled pass (:mod:`deltarobot._metric_kernels`, which the batch engine also
calls inside its loop). Definitions (also in docs/metrics.md):

* RMS joint error [rad] and RMS end-effector error per axis [m] over ``t >= t_steady``
  (2 s by default, the thesis's "steady state before 2 s");
* convergence time [s]: the earliest time after which every joint error stays below
  ``tol`` (5e-3 rad by default; the thesis's 2e-3 rad is an RMS, its peaks are larger),
  ``inf`` if the errors never settle;
* maximum joint and end-effector errors over ``t >= t_steady``;
* peak and RMS torque per joint [N m] over the whole run, and the peak over
  ``t >= t_steady`` (the whole-run peak is often the start transient at the limit);
* chattering index [N m/s]: mean over the joints of the total variation of τ per
  second over ``t >= t_steady``;
* control energy [J]: ``∫ Σ |τ_i θ̇_i| dt``, the mechanical work the motors deliver.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._metric_kernels import METRICS, N_METRICS, STEADY_SLACK, metric_vector

FloatArray = NDArray[np.float64]

T_STEADY = 2.0  # s
CONVERGENCE_TOL = 5e-3  # rad


@dataclass(frozen=True)
class Metrics:
    """Metrics of one run; arrays are per joint or per axis (x, y, z)."""

    rms_joint_error_rad: list[float]
    rms_xyz_error_m: list[float]
    max_joint_error_rad: list[float]
    max_xyz_error_m: list[float]
    convergence_time_s: float
    peak_torque_Nm: list[float]
    peak_steady_torque_Nm: list[float]
    rms_torque_Nm: list[float]
    chattering_Nm_per_s: float
    control_energy_J: float
    t_steady_s: float
    convergence_tol_rad: float
    # with the drive chain in the loop (docs/drive.md); None in torque mode
    peak_current_A: list[float] | None = None
    rms_current_A: list[float] | None = None
    electrical_energy_J: float | None = None
    copper_loss_J: float | None = None
    shaft_work_J: float | None = None
    magnetic_energy_change_J: float | None = None

    def to_dict(self) -> dict[str, object]:
        """Plain JSON-ready dictionary (``inf`` stays a float; json writes it as Infinity)."""
        return asdict(self)


def _check_steady(t: FloatArray, t_steady: float) -> None:
    if int(np.count_nonzero(t >= t_steady - STEADY_SLACK)) < 2:
        raise ValueError(
            f"the run ends at t={t[-1]:.6g} s, before the steady-state window t >= {t_steady} s; "
            "run longer or lower t_steady"
        )


def rms(x: FloatArray, axis: int = 0) -> FloatArray:
    """Root mean square along ``axis`` (for series of one's own; a run's metrics come
    from :func:`compute`)."""
    return np.sqrt(np.mean(np.square(x), axis=axis))


def from_vector(vector: FloatArray, t_steady: float, tol: float) -> Metrics:
    """The :class:`Metrics` of a metric vector (layout ``_metric_kernels.METRICS``)."""
    fields: dict[str, Any] = {
        name: list(value) if isinstance(value, tuple) else value
        for name, value in METRICS.unpack(vector).items()
    }
    return Metrics(**fields, t_steady_s=float(t_steady), convergence_tol_rad=float(tol))


def time_at_limit(
    t: FloatArray, tau: FloatArray, limit: float, t_steady: float = T_STEADY
) -> tuple[float, tuple[int, ...]]:
    """The fraction of the samples at ``t >= t_steady`` where a joint torque of ``tau``
    (N, 3) [N m] is at ``±limit``, and the joints (1-based) that reach it there; ``(0, ())``
    without a limit or a steady window."""
    steady = t >= t_steady - STEADY_SLACK
    if not math.isfinite(limit) or not steady.any():
        return 0.0, ()
    at = np.abs(tau[steady]) >= limit * (1 - 1e-9)
    joints = tuple(int(j) + 1 for j in np.flatnonzero(at.any(axis=0)))
    return float(at.any(axis=1).mean()), joints


def compute(
    t: FloatArray,
    q: FloatArray,
    q_ref: FloatArray,
    dq: FloatArray,
    tau: FloatArray,
    p: FloatArray,
    p_ref: FloatArray,
    t_steady: float = T_STEADY,
    tol: float = CONVERGENCE_TOL,
) -> Metrics:
    """All metrics of a run from its time series (each (N, 3), ``t`` (N,)) [s, rad, N m, m].

    Raises
    ------
    ValueError
        The run is shorter than ``t_steady``.
    """
    _check_steady(t, t_steady)
    vector = np.empty(N_METRICS)
    metric_vector(t, q, q_ref, dq, tau, p, p_ref, t_steady, tol, vector)
    return from_vector(vector, t_steady, tol)


def with_drive(m: Metrics, drive: dict[str, Any], duration: float) -> Metrics:
    """``m`` with the drive's metrics, from the loop's per-joint integrals ``drive``
    (``peak_current_A``, ``current_squared_A2s``, ``electrical_J``, ``copper_J``,
    ``shaft_J`` per joint, and ``magnetic_change_J``), integrated at the loop's full rate."""
    return replace(
        m,
        peak_current_A=[float(v) for v in drive["peak_current_A"]],
        rms_current_A=[math.sqrt(v / duration) for v in drive["current_squared_A2s"]],
        electrical_energy_J=float(sum(drive["electrical_J"])),
        copper_loss_J=float(sum(drive["copper_J"])),
        shaft_work_J=float(sum(drive["shaft_J"])),
        magnetic_energy_change_J=float(drive["magnetic_change_J"]),
    )
