"""The MuJoCo plant against the exact rigid model, open loop on the same torques."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .._jit import njit
from .._kinematics_kernels import N_WORK, OK
from ..dynamics import _kernels as DK
from ..dynamics.rigid import RigidModel
from ..errors import SimulationDivergedError
from ..kinematics import DIRECT_SINGULARITY_TOL as _SING_TOL
from ..robot import DeltaRobot
from ._mjcf import DEFAULT_INTEGRATOR, DEFAULT_SOLIMP, DEFAULT_TIMESTEP, Integrator
from .mujoco import MujocoPlant

if TYPE_CHECKING:  # pragma: no cover
    from ..trajectories import Trajectory

__all__ = ["validate_against_rigid"]


@njit
def _rigid_accel(geom, params, q, dq, tau, work, p, jac, jdot, m, c, g, minv, rhs, out):
    status = DK.model_terms(geom, params, q, dq, work, p, jac, jdot, m, c, g, _SING_TOL)
    if status != OK:
        return status
    for i in range(3):
        rhs[i] = tau[i] - g[i] - (c[i, 0] * dq[0] + c[i, 1] * dq[1] + c[i, 2] * dq[2])
    if not DK.solve3(m, rhs, minv, out):
        return -1
    return OK


@njit
def _rigid_zoh_rk4(geom, params, q0, dq0, tau, hold, substeps, q_out, dq_out):
    """RK4 of the rigid model over zero-order-hold torques ``tau`` (N, 3), each held
    for ``hold`` [s] in ``substeps`` RK4 steps; states after each hold into
    ``q_out``, ``dq_out`` (N, 3). Returns 0 or the kinematics status that stopped it."""
    work = np.empty((N_WORK, 3, 3))
    p = np.empty(3)
    jac = np.empty((3, 3))
    jdot = np.empty((3, 3))
    m = np.empty((3, 3))
    c = np.empty((3, 3))
    g = np.empty(3)
    minv = np.empty((3, 3))
    rhs = np.empty(3)
    q = q0.copy()
    dq = dq0.copy()
    qs = np.empty(3)
    dqs = np.empty(3)
    k1 = np.empty(3)
    k2 = np.empty(3)
    k3 = np.empty(3)
    k4 = np.empty(3)
    h = hold / substeps
    for n in range(tau.shape[0]):
        tn = tau[n]
        for _ in range(substeps):
            st = _rigid_accel(geom, params, q, dq, tn, work, p, jac, jdot, m, c, g, minv, rhs, k1)
            for i in range(3):
                qs[i] = q[i] + 0.5 * h * dq[i]
                dqs[i] = dq[i] + 0.5 * h * k1[i]
            st |= _rigid_accel(
                geom, params, qs, dqs, tn, work, p, jac, jdot, m, c, g, minv, rhs, k2
            )
            for i in range(3):
                qs[i] = q[i] + 0.5 * h * (dq[i] + 0.5 * h * k1[i])
                dqs[i] = dq[i] + 0.5 * h * k2[i]
            st |= _rigid_accel(
                geom, params, qs, dqs, tn, work, p, jac, jdot, m, c, g, minv, rhs, k3
            )
            for i in range(3):
                qs[i] = q[i] + h * (dq[i] + 0.5 * h * k2[i])
                dqs[i] = dq[i] + h * k3[i]
            st |= _rigid_accel(
                geom, params, qs, dqs, tn, work, p, jac, jdot, m, c, g, minv, rhs, k4
            )
            if st != OK:
                return st
            for i in range(3):
                q[i] += h * dq[i] + h * h / 6.0 * (k1[i] + k2[i] + k3[i])
                dq[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        for i in range(3):
            q_out[n, i] = q[i]
            dq_out[n, i] = dq[i]
    return OK


def validate_against_rigid(
    robot: DeltaRobot,
    duration: float = 1.0,
    *,
    timestep: float = DEFAULT_TIMESTEP,
    integrator: Integrator | str = DEFAULT_INTEGRATOR,
    control_period: float = 1e-3,
    rigid_substeps: int = 8,
    solref: tuple[float, float] | None = None,
    solimp: tuple[float, float, float, float, float] = DEFAULT_SOLIMP,
    trajectory: Trajectory | None = None,
) -> dict[str, Any]:
    """Run the MuJoCo plant and the rigid model open loop on the same torques.

    Both start on ``trajectory`` (default the thesis circle: radius 0.254 m, centre
    (0, 0, -0.762) m, 0.5 Hz) at t = 0 with its joint reference state
    (:func:`deltarobot.references.joint_reference`); both receive the RigidModel's
    inverse-dynamics torques along it, each evaluated at the middle of a control
    period and held for it (zero-order hold). The rigid model is integrated by RK4
    with ``rigid_substeps`` steps per period (compiled).

    Parameters
    ----------
    robot : DeltaRobot
    duration : float
        Simulated time [s], > 0; rounded to whole control periods.
    timestep, integrator, solref, solimp
        Of the MuJoCo plant (see :class:`MujocoPlant`).
    control_period : float
        Torque hold time [s], a whole multiple of ``timestep``.
    rigid_substeps : int
        RK4 steps of the rigid model per control period, >= 1.
    trajectory : Trajectory, optional
        Platform path; default :class:`deltarobot.trajectories.Circle`.

    Returns
    -------
    dict
        ``max_joint_deviation_rad`` (max over time and joints of |θ_mujoco - θ_rigid|),
        ``max_constraint_error_m`` (largest connect gap seen at the control instants),
        ``final_joint_deviation_rad``, ``max_reference_deviation_rad`` (how far the
        rigid model drifted open loop from the circle, for scale), ``robot``,
        ``duration_s``, ``timestep_s``, ``integrator``, ``control_period_s``.

    Raises
    ------
    ValueError
        Bad duration, period or substeps; ``control_period`` not a multiple of
        ``timestep``.
    UnreachableError, SingularityError
        The path leaves ``robot``'s workspace or comes near a singularity.
    MissingExtraError
        ``mujoco`` is not installed.
    SimulationDivergedError
        Either model left its workspace or went unstable.
    """
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a finite time > 0 s, got {duration!r}")
    if not (math.isfinite(control_period) and control_period > 0):
        raise ValueError(f"control_period must be > 0 s, got {control_period!r}")
    if not (isinstance(rigid_substeps, int) and rigid_substeps >= 1):
        raise ValueError(f"rigid_substeps must be an integer >= 1, got {rigid_substeps!r}")
    n = max(1, round(duration / control_period))
    plant = MujocoPlant(robot, timestep, integrator, solref, solimp)
    plant._substeps(control_period)  # fail early with the plant's message
    model = RigidModel(robot)
    t_mid = (np.arange(n) + 0.5) * control_period
    from ..references import joint_reference
    from ..trajectories import Circle

    path = Circle() if trajectory is None else trajectory
    mid = joint_reference(robot, path, t_mid)
    tau = np.ascontiguousarray(model.inverse_dynamics(mid.q, mid.dq, mid.ddq))
    ref = joint_reference(robot, path, np.arange(n + 1) * control_period)
    q_ref = ref.q
    q0, dq0 = ref.q[0].copy(), ref.dq[0].copy()

    q_rigid = np.empty((n, 3))
    dq_rigid = np.empty((n, 3))
    status = _rigid_zoh_rk4(
        robot.geometry(),
        model.params,
        q0,
        dq0,
        tau,
        control_period,
        rigid_substeps,
        q_rigid,
        dq_rigid,
    )
    if status != OK:
        raise SimulationDivergedError(
            f"the rigid model of {robot.name!r} left its workspace or met a singularity "
            f"(kinematics status {status}) during the open-loop validation run"
        )
    plant.reset(q0, dq0)
    q_mj = np.empty((n, 3))
    gap = 0.0
    for k in range(n):
        q_mj[k], _ = plant.step(tau[k], control_period)
        gap = max(gap, plant.constraint_error())
    dev = np.abs(q_mj - q_rigid)
    return {
        "max_joint_deviation_rad": float(dev.max()),
        "max_constraint_error_m": gap,
        "final_joint_deviation_rad": float(dev[-1].max()),
        "max_reference_deviation_rad": float(np.abs(q_rigid - q_ref[1:]).max()),
        "robot": robot.name,
        "duration_s": n * control_period,
        "timestep_s": plant.timestep,
        "integrator": plant.integrator.value,
        "control_period_s": control_period,
    }
