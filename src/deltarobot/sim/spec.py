"""The loop specification: everything constant over one run, built in one place.

:func:`build_spec` turns a :class:`~deltarobot.scenarios.Scenario` into a
:class:`LoopSpec`, a named tuple of arrays and scalars that the compiled kernels take
as one argument (model / data, as Pinocchio splits them: the work arrays are the
:class:`~deltarobot.sim.records.Scratch`). It is the only reader of the scenario's
time grid (:attr:`Scenario.timing`), effective torque limit and control mode, and
:func:`loop_path` the only place that says
which path runs a scenario. A batch (``deltarobot.studies.batch``) is one such record per
run, on one shared reference.
"""

from __future__ import annotations

import functools
import math
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from .. import _kinematics_kernels as K
from .._kinematics_kernels import N_WORK
from ..control import CompiledController, ReferenceSample
from ..disturbances import SinusoidalDisturbance
from ..drive._kernels import COULOMB_SMOOTHING, DRIVE
from ..dynamics import ConstantLumpedModel
from ..dynamics._kernels import model_terms
from ..dynamics.lumped import lumped_coefficients
from ..dynamics.rigid import rigid_coefficients
from ..errors import ScenarioError, SimulationDivergedError
from ..kinematics import DIRECT_SINGULARITY_TOL
from ..references import JointReference, joint_reference
from ..robot import DeltaRobot
from ..scenarios import ControllerModel, DelayCompensation, PlantKind, Scenario
from ..shaping import Shaped
from ..timing import Timing
from ..trajectories import Trajectory
from . import records as R
from .records import LoopSpec

FloatArray = NDArray[np.float64]


class Path(Enum):
    """Which implementation of the loop runs a scenario."""

    COMPILED = "compiled"  # built-in controller, analytic plant: one numba kernel
    GENERIC = "generic"  # a controller written in Python, analytic plant
    STEPPING = "stepping"  # a stepping plant (MuJoCo), built-in controller


def loop_path(scenario: Scenario) -> Path:
    """The path that runs ``scenario``.

    Raises
    ------
    ScenarioError
        A combination no path supports (a Python controller on the MuJoCo plant).
    """
    builtin = isinstance(scenario.controller, CompiledController)
    if scenario.plant is PlantKind.MUJOCO:
        if not builtin:
            raise ScenarioError(
                f"the MuJoCo plant runs built-in controllers only; "
                f"{type(scenario.controller).__name__} is a Python controller (run it on "
                "plant.model = 'rigid' or 'lumped')"
            )
        return Path.STEPPING
    return Path.COMPILED if builtin else Path.GENERIC


def plant_robot(scenario: Scenario) -> DeltaRobot:
    """The robot that plays the plant: the nominal one changed by the scenario's mismatch."""
    return scenario.mismatch.apply(scenario.robot)


def half_step_reference(scenario: Scenario) -> JointReference:
    """Joint reference on the half-step grid ``t = k h / 2``, ``k = 0 … 2N`` (checked), of
    the scenario's trajectory shaped by its ``shaping`` when it has one.

    The last few are kept (their arrays are read-only), so the runs of one path — a
    batch, a sweep through ``simulate`` — share one.

    Raises
    ------
    UnreachableError, SingularityError
        The trajectory leaves the workspace.
    """
    timing = scenario.timing
    path = scenario.trajectory
    if scenario.shaping is not None:
        path = Shaped(path, scenario.shaping)
    key = (scenario.robot, path, timing.n_steps, timing.step)
    try:
        hash(key)
    except TypeError:  # a trajectory of the user's that cannot be a key
        return _reference_on_grid.__wrapped__(*key)
    return _reference_on_grid(*key)  # type: ignore[arg-type]  # hashable: checked above


@functools.lru_cache(maxsize=8)
def _reference_on_grid(
    robot: DeltaRobot, trajectory: Trajectory, n_steps: int, step: float
) -> JointReference:
    t = np.arange(2 * n_steps + 1) * (0.5 * step)
    return joint_reference(robot, trajectory, t)


def disturbance_table(scenario: Scenario) -> FloatArray:
    """Sinusoidal disturbance as the kernel's (3, K, 3) table of amplitude, ω, phase."""
    if scenario.disturbance is None:
        return np.zeros((3, 1, 3))
    dist = scenario.disturbance
    sin = dist if isinstance(dist, SinusoidalDisturbance) else dist.as_sinusoidal()
    amp = sin.amplitude_array
    k = amp.shape[1]
    table = np.empty((3, k, 3))
    table[:, :, 0] = amp
    table[:, :, 1] = 2.0 * math.pi * sin.frequency_array[None, :]
    table[:, :, 2] = sin.phase_array
    if scenario.disturbance_phase is not None:
        offset = np.asarray(scenario.disturbance_phase, dtype=float)
        if offset.shape != (3, k):
            raise ScenarioError(
                f"disturbance.phase_offset has shape {offset.shape}; the disturbance has "
                f"{k} sinusoid(s) per joint, so it must be (3, {k})"
            )
        table[:, :, 2] += offset
    return table


def run_settings(scenario: Scenario, timing: Timing) -> FloatArray:
    """The kernel's per-run settings vector (layout ``records.RUN``)."""
    run = R.RUN.zeros()
    if scenario.payload is not None:
        pl = scenario.payload
        R.RUN.fill(
            run,
            payload_mass=pl.mass,
            payload_period=pl.period,
            payload_duty=pl.duty,
            payload_phase=pl.phase,
        )
    sensor = scenario.sensor
    R.RUN.fill(
        run,
        noise_q=sensor.noise_q,
        noise_dq=sensor.noise_dq,
        quantum=2.0 * math.pi / sensor.counts_per_rev if sensor.counts_per_rev else 0.0,
        delay=timing.delay_cycles,
        align=float(scenario.delay_compensation is DelayCompensation.ALIGN),
        gear_compensation=float(scenario.gear_compensation),
        gear_side_torque=scenario.gear_side_torque,
        seed=sensor.seed,
    )
    if scenario.friction is not None:
        R.RUN.fill(run, friction=scenario.friction.params())
    return run


#: the largest ``ω h`` of a plant substep with the drive on: RK4 then shifts an undamped
#: mode's frequency by (ωh)⁴/120 ≈ 0.3 % and damps it by ζ ≈ 0.002
MAX_RATE_STEP = 0.8


def drive_settings(
    scenario: Scenario, timing: Timing, plant_params: FloatArray, q0: FloatArray
) -> tuple[FloatArray, FloatArray, int]:
    """The drive's parameter vector, its initial ``[q_m, ω, i]`` (9,) and the plant
    substeps per loop step.

    The run starts at rest: the gear wound by the plant's gravity torque at ``q0`` (its
    deflection ``G / k`` beyond half the play) and the current that holds it. The
    substeps keep ``ω h_s <= MAX_RATE_STEP`` for the gear's mode
    ``ω = √(k (1/J_m' + 1/M_ii))`` at ``q0`` and for the motor's Coulomb and viscous rates.
    """
    drive = scenario.drive
    if drive.ideal:
        return DRIVE.zeros(), np.zeros(9), 1
    d = drive.params()
    geom = scenario.robot.geometry()
    kin = np.empty((N_WORK, 3, 3))
    m, c, g = np.empty((3, 3)), np.empty((3, 3)), np.empty(3)
    st = model_terms(
        geom, plant_params, q0, np.zeros(3), kin, np.empty(3), np.empty((3, 3)),
        np.empty((3, 3)), m, c, g, DIRECT_SINGULARITY_TOL,
    )  # fmt: skip
    if st != 0:
        raise ScenarioError("the drive's start pose is singular or out of reach")
    n, k = drive.ratio, drive.stiffness
    deflection = g / k + np.sign(g) * 0.5 * drive.backlash
    current = g / (drive.efficiency * n * drive.torque_constant)
    xd0 = np.concatenate([q0 + deflection, np.zeros(3), current])
    reflected = drive.reflected_inertia
    rates = [
        math.sqrt(k * (1.0 / reflected + 1.0 / float(np.min(np.diag(m))))),
        n * drive.motor_coulomb / (COULOMB_SMOOTHING * reflected),
        drive.motor_viscous / drive.rotor_inertia,
    ]
    substeps = max(1, math.ceil(max(rates) * timing.step / MAX_RATE_STEP))
    return d, xd0, substeps


def build_spec(scenario: Scenario, reference: JointReference | None = None) -> LoopSpec:
    """The loop specification of ``scenario`` (``reference`` when it is already known).

    Raises
    ------
    UnreachableError, SingularityError
        The trajectory leaves the workspace.
    ScenarioError
        A combination that no path supports.
    """
    loop_path(scenario)
    timing = scenario.timing
    ref = half_step_reference(scenario) if reference is None else reference
    robot = scenario.robot
    plant = plant_robot(scenario)
    rigid_plant = scenario.plant is not PlantKind.LUMPED
    plant_params = rigid_coefficients(plant) if rigid_plant else lumped_coefficients(plant)
    model_params = (
        rigid_coefficients(robot)
        if scenario.controller_model is ControllerModel.RIGID
        else lumped_coefficients(robot)
    )
    fixed = np.zeros((3, 3, 3))
    frozen = scenario.controller_model is ControllerModel.LUMPED_FROZEN
    if frozen:
        constant = ConstantLumpedModel(robot, ref.q[0])
        fixed[0], fixed[1], fixed[2, 0] = constant.m0, constant.c0, constant.g0
    ctrl = scenario.controller
    kind, gains = (
        (ctrl.kind, ctrl.gain_vector)
        if isinstance(ctrl, CompiledController)
        else (R.PYTHON_CONTROLLER, np.zeros(1))
    )
    nz = int(ctrl.n_states)
    # at rest on the first point, or off it by the scenario's initial error
    q0 = ref.q[0] + np.asarray(scenario.initial_error)
    z0 = np.asarray(
        ctrl.initial_state_at(q0, ReferenceSample(ref.q[0], ref.dq[0], ref.ddq[0]))
        if isinstance(ctrl, CompiledController)
        else ctrl.initial_state(),
        dtype=float,
    )
    x0 = np.concatenate([q0, np.zeros(3), z0])
    drive, xd0, substeps = drive_settings(scenario, timing, plant_params, x0[0:3])
    return LoopSpec(
        robot.geometry(), plant_params, model_params, frozen, fixed,  # the two models
        kind, gains, nz, float(scenario.effective_torque_limit),  # the controller
        run_settings(scenario, timing), disturbance_table(scenario), x0,  # this run
        timing.step, timing.n_steps, timing.sampled, timing.ratio,  # the time grid
        ref.q, ref.dq, ref.ddq,  # the reference on the half-step grid
        drive, xd0, substeps,  # the drive chain
    )  # fmt: skip


_STATUS_TEXT = {
    K.UNREACHABLE: "the forearms cannot close the loops (the platform left the workspace)",
    K.DIRECT_SINGULAR: "a direct singularity (the platform Jacobian cannot be inverted)",
    K.DEGENERATE: "a degenerate pose",
    R.DIVERGED: "a non-finite or runaway state (|θ̇| > 1000 rad/s or NaN)",
    R.CONTROL_FAILED: "the control law refused to run (an unknown controller kind, or a "
    "sampled-only law without its control period)",
}


def controller_label(scenario: Scenario) -> str:
    """The controller's name as a run reports it (its class for a Python controller)."""
    ctrl = scenario.controller
    return scenario.controller_name if isinstance(ctrl, CompiledController) else type(ctrl).__name__


def diverged(
    scenario: Scenario, status: int, step: int, x: FloatArray, h: float | None = None
) -> SimulationDivergedError:
    """The error for a run that stopped at ``step`` (of ``h`` [s]) with loop status ``status``."""
    why = _STATUS_TEXT.get(int(status), f"status {status}")
    step_s = scenario.timing.step if h is None else h
    return SimulationDivergedError(
        f"scenario {scenario.name!r} with controller {controller_label(scenario)!r} diverged at "
        f"t = {step * step_s:.4f} s: {why}; state q = {np.round(x[0:3], 6).tolist()} rad, "
        f"dq = {np.round(x[3:6], 4).tolist()} rad/s"
    )
