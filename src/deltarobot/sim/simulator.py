"""``simulate(scenario)``: build the arrays, run the loop, wrap the result.

Built-in controllers on an analytic plant run on the compiled path
(:mod:`deltarobot.sim._compiled`); a controller written in Python runs on the generic
path (:mod:`deltarobot.sim._generic`), which implements the same algorithm; a
stepping plant such as MuJoCo runs the controller at its physics rate.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .. import _kinematics_kernels as K
from ..control import CompiledController
from ..disturbances import SinusoidalDisturbance
from ..dynamics import ConstantLumpedModel
from ..dynamics.friction import N_FRICTION_PARAMS
from ..dynamics.lumped import lumped_coefficients
from ..dynamics.rigid import rigid_coefficients
from ..errors import ScenarioError, SimulationDivergedError
from ..references import JointReference, joint_reference
from ..robot import DeltaRobot
from ..scenarios import ControllerModel, ControlMode, PlantKind, Scenario
from . import _compiled as C
from .result import SimulationResult

FloatArray = NDArray[np.float64]

_STATUS_TEXT = {
    K.UNREACHABLE: "the forearms cannot close the loops (the platform left the workspace)",
    K.DIRECT_SINGULAR: "a direct singularity (the platform Jacobian cannot be inverted)",
    K.DEGENERATE: "a degenerate pose",
    C.DIVERGED: "a non-finite or runaway state (|θ̇| > 1000 rad/s or NaN)",
}


@dataclass(frozen=True)
class LoopInputs:
    """Everything the compiled loop reads, derived from a scenario (one run)."""

    geom: FloatArray
    plant_params: FloatArray
    model_params: FloatArray
    frozen: bool
    fixed: FloatArray
    run: FloatArray
    dist: FloatArray
    x0: FloatArray
    reference: JointReference  # on the half-step grid


def plant_robot(scenario: Scenario) -> DeltaRobot:
    """The robot that plays the plant: the nominal one changed by the scenario's mismatch."""
    return scenario.mismatch.apply(scenario.robot)


def half_step_reference(scenario: Scenario) -> JointReference:
    """Joint reference on the half-step grid ``t = k h / 2``, ``k = 0 … 2N`` (checked)."""
    t = np.arange(2 * scenario.n_steps + 1) * (0.5 * scenario.dt)
    return joint_reference(scenario.robot, scenario.trajectory, t)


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


def run_settings(scenario: Scenario) -> FloatArray:
    """The kernel's per-run settings vector (payload, sensor chain, seed)."""
    run = np.zeros(C.N_RUN)
    if scenario.payload is not None:
        run[C.R_PAYLOAD_MASS] = scenario.payload.mass
        run[C.R_PAYLOAD_PERIOD] = scenario.payload.period
        run[C.R_PAYLOAD_DUTY] = scenario.payload.duty
        run[C.R_PAYLOAD_PHASE] = scenario.payload.phase
    sensor = scenario.sensor
    run[C.R_NOISE_Q] = sensor.noise_q
    run[C.R_NOISE_DQ] = sensor.noise_dq
    run[C.R_QUANTUM] = 2.0 * math.pi / sensor.counts_per_rev if sensor.counts_per_rev else 0.0
    run[C.R_DELAY] = round(sensor.delay / scenario.control_period) if sensor.delay else 0
    run[C.R_SEED] = sensor.seed
    if scenario.friction is not None:
        run[C.R_FRICTION : C.R_FRICTION + N_FRICTION_PARAMS] = scenario.friction.params()
    return run


def loop_inputs(scenario: Scenario, reference: JointReference | None = None) -> LoopInputs:
    """Derive the compiled loop's inputs from ``scenario``."""
    ref = half_step_reference(scenario) if reference is None else reference
    robot = scenario.robot
    plant = plant_robot(scenario)
    plant_params = (
        lumped_coefficients(plant)
        if scenario.plant is PlantKind.LUMPED
        else rigid_coefficients(plant)
    )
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
    z0 = np.asarray(ctrl.initial_state(), dtype=float)
    # at rest on the first point, or off it by the scenario's initial error
    x0 = np.concatenate([ref.q[0] + np.asarray(scenario.initial_error), np.zeros(3), z0])
    return LoopInputs(
        robot.geometry(),
        plant_params,
        model_params,
        frozen,
        fixed,
        run_settings(scenario),
        disturbance_table(scenario),
        x0,
        ref,
    )


def effective_scenario(scenario: Scenario) -> Scenario:
    """The scenario as it runs: on the MuJoCo plant, the torque is held over each physics
    step, so the controller is sampled at ``plant_timestep`` and the log has that step."""
    if scenario.plant is not PlantKind.MUJOCO:
        return scenario
    return dataclasses.replace(
        scenario,
        dt=scenario.plant_timestep,
        mode=ControlMode.SAMPLED,
        control_period=scenario.plant_timestep,
    )


def _controller_label(scenario: Scenario) -> str:
    ctrl = scenario.controller
    return scenario.controller_name if isinstance(ctrl, CompiledController) else type(ctrl).__name__


def simulate(scenario: Scenario) -> SimulationResult:
    """Run ``scenario`` and return its :class:`SimulationResult`.

    Raises
    ------
    UnreachableError, SingularityError
        The trajectory leaves the workspace (checked before the run; the message names
        the time and the point).
    SimulationDivergedError
        The closed loop blew up; the message gives the time and the state.
    MissingExtraError
        A MuJoCo plant without the ``mujoco`` extra installed.
    """
    start = time.perf_counter()
    scenario = effective_scenario(scenario)
    inputs = loop_inputs(scenario)
    kernel = C.controller_step if scenario.plant is PlantKind.MUJOCO else C.run_one
    first_call = not kernel.signatures  # the loop kernel is loaded or compiled now
    loop_start = time.perf_counter()
    if scenario.plant is PlantKind.MUJOCO:
        from ._stepping import run_stepping

        series = run_stepping(scenario, inputs)
    elif isinstance(scenario.controller, CompiledController):
        series = _run_compiled(scenario, inputs)
    else:
        from ._generic import run_generic

        series = run_generic(scenario, inputs)
    loop_time = time.perf_counter() - loop_start
    x, tau, s, p = series
    ref = inputs.reference
    nz = x.shape[1] - 6
    info = {
        "scenario": scenario.name,
        "controller": _controller_label(scenario),
        "plant": scenario.plant.value,
        "controller_model": scenario.controller_model.value,
        "mode": scenario.mode.value,
        "dt_s": scenario.dt,
        "duration_s": scenario.duration,
        "wall_time_s": time.perf_counter() - start,
        "loop_time_s": loop_time,
        "loop_includes_jit": first_call,
    }
    names = getattr(scenario.controller, "state_names", None)
    state_names = tuple(names) if names else tuple(f"z{i + 1}" for i in range(nz))
    return SimulationResult(
        t=ref.t[::2].copy(),
        q=x[:, 0:3],
        dq=x[:, 3:6],
        q_ref=ref.q[::2].copy(),
        dq_ref=ref.dq[::2].copy(),
        tau=tau,
        p=p,
        p_ref=ref.p[::2].copy(),
        s=s,
        z=x[:, 6:],
        state_names=state_names,
        robot=scenario.robot,
        info=info,
    )


def _run_compiled(scenario: Scenario, inputs: LoopInputs) -> tuple[FloatArray, ...]:
    ctrl = scenario.controller
    assert isinstance(ctrl, CompiledController)
    n = scenario.n_steps
    nz = ctrl.n_states
    out_x = np.zeros((n + 1, 6 + nz))
    out_tau = np.zeros((n + 1, 3))
    out_s = np.zeros((n + 1, 3))
    out_p = np.zeros((n + 1, 3))
    ref = inputs.reference
    status, last = C.run_one(
        inputs.geom,
        inputs.plant_params,
        inputs.model_params,
        inputs.frozen,
        inputs.fixed,
        ctrl.kind,
        ctrl.gain_vector,
        nz,
        scenario.torque_limit,
        inputs.run,
        inputs.dist,
        inputs.x0,
        scenario.dt,
        n,
        0 if scenario.mode is ControlMode.CONTINUOUS else 1,
        scenario.control_ratio,
        ref.q,
        ref.dq,
        ref.ddq,
        out_x,
        out_tau,
        out_s,
        out_p,
    )
    if status != 0:
        raise diverged(scenario, status, last, out_x[min(last, n)])
    return out_x, out_tau, out_s, out_p


def diverged(scenario: Scenario, status: int, step: int, x: FloatArray) -> SimulationDivergedError:
    """The error for a run that stopped at ``step`` with loop status ``status``."""
    why = _STATUS_TEXT.get(int(status), f"status {status}")
    return SimulationDivergedError(
        f"scenario {scenario.name!r} with controller {_controller_label(scenario)!r} diverged at "
        f"t = {step * scenario.dt:.4f} s: {why}; state q = {np.round(x[0:3], 6).tolist()} rad, "
        f"dq = {np.round(x[3:6], 4).tolist()} rad/s"
    )
