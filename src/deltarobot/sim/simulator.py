"""``simulate(scenario)``: build the loop specification, run its path, wrap the result.

Built-in controllers on an analytic plant run on the compiled path
(:mod:`deltarobot.sim._compiled`); a controller written in Python runs on the generic
path (:mod:`deltarobot.sim._generic`), which drives the same kernels from Python; a
stepping plant such as MuJoCo steps at its physics rate (:mod:`deltarobot.sim._stepping`).
All three read one :class:`~deltarobot.sim.records.LoopSpec` from
:func:`~deltarobot.sim.spec.build_spec`.
"""

from __future__ import annotations

import dataclasses
import time
import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._compiling import first_call, is_first_call
from ..budget import check_memory, run_bytes
from ..errors import InvalidInputError, ResultWarning, ScenarioError
from ..metrics import T_STEADY, time_at_limit
from ..references import JointReference
from ..scenarios import PlantKind, Scenario
from ..trajectories import name_of
from . import _compiled as C
from ._drive_loop import drive_summary
from ._generic import LoopStopped, run_generic
from ._stages import plant_acceleration
from ._stepping import run_stepping
from .records import LoopSpec, Outputs, has_drive, new_outputs
from .result import SimulationResult
from .spec import (
    Path,
    build_spec,
    controller_label,
    disturbance_table,
    diverged,
    half_step_reference,
    loop_path,
    plant_robot,
)

__all__ = [
    "disturbance_table",
    "half_step_reference",
    "loop_notes",
    "run_spec",
    "saturation_note",
    "simulate",
]

FloatArray = NDArray[np.float64]


def loop_notes(scenario: Scenario) -> list[str]:
    """What the loop does differently from what the scenario's keys alone suggest."""
    notes = []
    if scenario.plant is PlantKind.MUJOCO and scenario.dt != scenario.plant_timestep:
        notes.append(
            f"on the MuJoCo plant the loop steps at plant.timestep = {scenario.plant_timestep:g} s;"
            f" simulation.dt = {scenario.dt:g} s is used by the analytic plants only"
        )
    return notes


def saturation_note(t: FloatArray, tau: FloatArray, limit: float) -> str | None:
    """What to say about a run whose torque ``tau`` (N, 3) [N m] is at ``±limit`` after the
    start (t >= 2 s, where the metrics are taken), or None when it never is."""
    fraction, joints = time_at_limit(t, tau, limit)
    if not joints:
        return None
    return (
        f"the torque is at its ±{limit:g} N m limit for {100 * fraction:.3g} % of "
        f"t ≥ {T_STEADY:g} s (joint{'s' * (len(joints) > 1)} {', '.join(map(str, joints))}): "
        "the controller asks for more than the actuators give, so the metrics are those of a "
        "saturated loop"
    )


def run_spec(scenario: Scenario, spec: LoopSpec) -> Outputs:
    """Run ``spec`` (built from ``scenario``) on the path that ``scenario`` needs.

    Raises
    ------
    SimulationDivergedError
        The loop stopped; the message gives the time, the reason and the state.
    MissingExtraError
        A MuJoCo plant without the ``mujoco`` extra installed.
    """
    path = loop_path(scenario)
    out = new_outputs(spec.n_steps, spec.nz, drive=has_drive(spec))
    try:
        if path is Path.COMPILED:
            status, last = C.loop_kernel(spec)(spec, out)
            if status != 0:
                raise LoopStopped(int(status), int(last))
        elif path is Path.GENERIC:
            run_generic(spec, scenario.controller, out)
        else:
            from ..plants.mujoco import MujocoPlant  # the optional extra, loaded when used

            run_stepping(spec, MujocoPlant(plant_robot(scenario), timestep=spec.h), out)
    except LoopStopped as stop:
        state = out.x[min(stop.step, spec.n_steps)]
        raise diverged(scenario, stop.status, stop.step, state, spec.h) from None
    return out


def simulate(scenario: Scenario, reference: JointReference | None = None) -> SimulationResult:
    """Run ``scenario`` and return its :class:`SimulationResult`.

    ``reference``, when given, is tracked instead of the scenario's trajectory: a
    :class:`JointReference` on the loop's half-step grid (the times of
    ``half_step_reference(scenario)``), e.g. one with a learned correction
    (:mod:`deltarobot.learning`); the result's ``q_ref``, ``dq_ref``, ``p_ref`` are its own.

    Raises
    ------
    UnreachableError, SingularityError
        The trajectory leaves the workspace (checked before the run; the message names
        the time and the point).
    SimulationDivergedError
        The closed loop blew up; the message gives the time and the state.
    ScenarioError
        ``scenario`` is not a Scenario, or a combination no path supports.
    ResourceError
        The run would need more memory than the budget (``deltarobot.budget``).
    MissingExtraError
        A MuJoCo plant without the ``mujoco`` extra installed.
    InvalidInputError
        ``reference`` is not a JointReference on the loop's half-step grid.
    """
    start = time.perf_counter()
    if not isinstance(scenario, Scenario):
        raise ScenarioError(
            f"simulate() takes a Scenario (dr.load_scenario(...)), got {type(scenario).__name__}"
        )
    scenario = dataclasses.replace(scenario)  # checked again: a Scenario is frozen, not sealed
    timing = scenario.timing
    drive = not scenario.drive.ideal
    check_memory(
        run_bytes(timing.n_steps, int(scenario.controller.n_states), drive),
        f"a run of {timing.n_steps} steps ({scenario.duration:g} s at {timing.step:g} s)",
        "shorten simulation.duration or lengthen simulation.dt",
    )
    if reference is None:
        reference = half_step_reference(scenario)
    else:
        _check_grid(reference, timing.n_steps, timing.step)
    spec = build_spec(scenario, reference)
    path = loop_path(scenario)
    # a kernel the path calls: compiled in this process yet, or not
    kernel = {Path.STEPPING: C.controller_step, Path.GENERIC: plant_acceleration}.get(path)
    kernel = kernel or C.loop_kernel(spec)
    compile_start = time.perf_counter()
    if is_first_call(kernel):  # compile (or load) on a short copy: kept out of the loop time
        with first_call(kernel):
            short = short_copy(scenario)
            run_spec(short, build_spec(short, half_step_reference(short)))
    compile_time = time.perf_counter() - compile_start
    loop_start = time.perf_counter()
    out = run_spec(scenario, spec)
    loop_time = time.perf_counter() - loop_start
    info: dict[str, Any] = {
        "scenario": scenario.name,
        "controller": controller_label(scenario),
        "trajectory": _trajectory_name(scenario),
        "plant": scenario.plant.value,
        "controller_model": scenario.controller_model.value,
        "mode": scenario.mode.value,
        "dt_s": spec.h,
        "control_period_s": spec.ratio * spec.h,
        "duration_s": scenario.duration,
        "wall_time_s": time.perf_counter() - start,
        "loop_time_s": loop_time,
        "compile_time_s": compile_time,
        "notes": loop_notes(scenario),
    }
    names = getattr(scenario.controller, "state_names", None)
    state_names = tuple(names) if names else tuple(f"z{i + 1}" for i in range(spec.nz))
    t = reference.t[::2].copy()
    if note := saturation_note(t, out.tau, scenario.effective_torque_limit):
        info["notes"].append(note)
        warnings.warn(note, ResultWarning, stacklevel=2)
    return SimulationResult(
        t=t,
        q=out.x[:, 0:3],
        dq=out.x[:, 3:6],
        q_ref=spec.q_ref[::2].copy(),
        dq_ref=spec.dq_ref[::2].copy(),
        tau=out.tau,
        p=out.p,
        p_ref=reference.p[::2].copy(),
        s=out.s,
        z=out.x[:, 6:],
        state_names=state_names,
        robot=scenario.robot,
        info=info,
        **_drive_series(spec, out, info),
    )


def _check_grid(reference: object, n_steps: int, step: float) -> None:
    """Refuse a ``reference`` that is not a JointReference at ``t = k step / 2``,
    ``k = 0 … 2 n_steps``."""
    grid = np.arange(2 * n_steps + 1) * (0.5 * step)
    if not isinstance(reference, JointReference):
        raise InvalidInputError(
            f"reference must be a JointReference, got {type(reference).__name__}"
        )
    if reference.t.shape != grid.shape or not np.allclose(reference.t, grid, rtol=0, atol=1e-9):
        span = f" from {reference.t[0]:g} to {reference.t[-1]:g} s" if len(reference) else ""
        raise InvalidInputError(
            f"reference must be on the loop's half-step grid: {grid.size} times "
            f"t = k × {0.5 * step:g} s, got {len(reference)} times{span}"
        )


def _drive_series(spec: LoopSpec, out: Outputs, info: dict[str, Any]) -> dict[str, FloatArray]:
    """The drive's series for the result, its integrals into ``info["drive"]``."""
    if not has_drive(spec):
        return {}
    info["drive"] = drive_summary(spec.drive, out.stats, out.i, spec.substeps)
    return {"current": out.i, "voltage": out.u, "motor_angle": out.qm}


def _trajectory_name(scenario: Scenario) -> str:
    """The trajectory's name (``trajectories.NAMES``), its class's for one of your own."""
    try:
        return name_of(scenario.trajectory)
    except ValueError:
        return type(scenario.trajectory).__name__


def short_copy(scenario: Scenario) -> Scenario:
    """``scenario`` shortened to two control periods or steps (the scenario itself where
    its time grid allows no such copy, e.g. a MuJoCo step that does not divide ``dt``)."""
    try:
        return dataclasses.replace(
            scenario, duration=2 * max(scenario.timing.control_period, scenario.dt)
        )
    except ScenarioError:
        return scenario
