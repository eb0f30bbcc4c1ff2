"""Scenarios from dictionaries and TOML files: :func:`scenario_from_dict`, :func:`load_scenario`.

A scenario file has these tables (every key optional except where noted; see
docs/scenarios.md and the built-in files for examples):

.. code-block:: toml

    name = "thesis-circle"
    description = "..."
    [robot]        preset = "thesis"; any DeltaRobot field overrides the preset
    [plant]        model = "rigid" | "lumped" | "mujoco"; timestep (mujoco) [s]
    [controller]   name = one of deltarobot.control.NAMES; model = "lumped" |
                   "lumped-frozen" | "rigid"; mode = "continuous" | "sampled";
                   period [s]; delay_compensation = "none" | "align";
                   gear_compensation = true | false (with a drive); gear_side_torque
                   [N m] (torque width of that compensation's tanh, needs it on);
                   [controller.gains] overrides fields of the gain set
    [trajectory]   name = one of deltarobot.trajectories.NAMES; other keys are its fields
    [disturbance]  thesis_scale (factor on §5.8's τ_d, 0 for none); phase_offset, 3 rows
                   of one offset per sinusoid [rad] added to its phase
    [payload]      mass [kg], period [s], duty, phase
    [mismatch]     mass_scale, inertia_scale, damping_scale, payload [kg] (the plant
                   differs from the controller's nominal model by these)
    [sensor]       noise_q [rad], noise_dq [rad/s], counts_per_rev, delay [s], seed
    [friction]     the plant's joint friction (deltarobot.dynamics.Friction fields), which
                   the controller's model does not know
    [shaping]      kind = "zv" | "zvd"; frequency [Hz]; damping: the reference shaped
                   against that mode (deltarobot.shaping)
    [drive]        preset = one of deltarobot.DRIVE_NAMES ("ideal", torque mode, by
                   default); any Drive field overrides the preset; another name is a
                   label of your own and then needs every field (needs mode = "sampled")
    [simulation]   duration [s], dt [s], torque_limit [N m], initial_error (3 joint
                   errors [rad]: the robot starts at rest that far off the path)
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from enum import Enum
from pathlib import Path
from typing import Any

from .. import presets, trajectories
from .._validate import is_real, real
from ..disturbances import ModelMismatch, PayloadSquareWave, ThesisDisturbance
from ..drive.model import PARAMETER_NAMES, Drive
from ..drive.presets import DRIVE_NAMES, drive_preset
from ..dynamics.friction import Friction
from ..errors import ScenarioError
from ..robot import DeltaRobot
from ..run_folder import inf_from_text
from ..shaping import InputShaper
from .builtin import read_scenario_text
from .controllers import build_controller
from .enums import ControllerModel, ControlMode, DelayCompensation, PlantKind
from .scenario import GEAR_SIDE_TORQUE, Scenario, Sensor

#: the top-level keys of a scenario file (two strings, the rest tables)
TOP_LEVEL_KEYS = frozenset(
    {
        "name",
        "description",
        "robot",
        "plant",
        "controller",
        "trajectory",
        "disturbance",
        "payload",
        "mismatch",
        "sensor",
        "simulation",
        "friction",
        "shaping",
        "drive",
    }
)


#: how deeply tables and arrays may nest in a scenario (the shipped ones need 4)
MAX_NESTING = 16


def _nesting_problem(data: Any) -> str | None:
    """Why ``data`` nests too deeply (None when it does not), found without recursion."""
    stack = [(data, 1)]
    while stack:
        value, depth = stack.pop()
        if depth > MAX_NESTING:
            return f"tables and arrays nest more than {MAX_NESTING} levels deep"
        children = value.values() if isinstance(value, dict) else value
        stack.extend((v, depth + 1) for v in children if isinstance(v, dict | list | tuple))
    return None


def _text(data: dict[str, Any], key: str, default: str) -> str:
    value = data.get(key, default)
    if not isinstance(value, str):
        raise ScenarioError(f"{key} must be a string, got {type(value).__name__} {value!r}")
    return value


def _table(data: dict[str, Any], key: str, allowed: set[str] | None = None) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ScenarioError(f"[{key}] must be a table, got {type(value).__name__}")
    if allowed is not None:
        unknown = set(value) - allowed
        if unknown:
            raise ScenarioError(
                f"unknown key(s) {sorted(unknown)} in [{key}]; allowed: {sorted(allowed)}"
            )
    return value


def _enum(cls: type[Enum], value: Any, key: str) -> Any:
    try:
        return cls(value)
    except ValueError:
        allowed = ", ".join(repr(m.value) for m in cls)
        raise ScenarioError(f"{key} = {value!r} is not allowed; choose one of {allowed}") from None


def _vector(value: Any, key: str) -> tuple[float, float, float]:
    if not (isinstance(value, list | tuple) and len(value) == 3 and all(map(is_real, value))):
        raise ScenarioError(f"{key} must be a list of 3 numbers [rad], got {value!r}")
    return (float(value[0]), float(value[1]), float(value[2]))


def _rows(value: Any, key: str) -> tuple[tuple[float, ...], ...] | None:
    if value is None:
        return None
    if not (
        isinstance(value, list) and all(isinstance(r, list) and all(map(is_real, r)) for r in value)
    ):
        raise ScenarioError(f"{key} must be a list of 3 lists of numbers [rad], got {value!r}")
    return tuple(tuple(float(v) for v in r) for r in value)


#: the keys of a scenario's ``[controller]`` table
CONTROLLER_KEYS = {
    "name", "model", "mode", "period", "delay_compensation", "gear_compensation",
    "gear_side_torque", "gains",
}  # fmt: skip


def _get_number(table: dict[str, Any], key: str, default: float, where: str) -> float:
    """``table[key]`` as a float; ``"inf"`` is infinity; other strings and bools are errors."""
    value = inf_from_text(table.get(key, default))
    if not is_real(value):
        raise ScenarioError(f"{where}.{key} must be a number, got {value!r}")
    return float(value)


def _payload(table: dict[str, Any]) -> PayloadSquareWave | None:
    """The ``[payload]`` table, None if absent; ``mass`` and ``period`` are required."""
    if not table:
        return None
    missing = [k for k in ("mass", "period") if k not in table]
    if missing:
        raise ScenarioError(
            "[payload] needs mass [kg] and period [s] (duty and phase are optional); "
            f"missing: {', '.join(missing)}"
        )
    return PayloadSquareWave(**table)


def _shaper(table: dict[str, Any]) -> InputShaper | None:
    """The ``[shaping]`` table (``kind``, ``frequency`` [Hz], ``damping``), None if absent."""
    if not table:
        return None
    if "frequency" not in table:
        raise ScenarioError("[shaping] needs frequency [Hz], the mode the shaper cancels")
    try:
        return InputShaper(
            table.get("kind", "zv"),
            _get_number(table, "frequency", 1.0, "shaping"),
            _get_number(table, "damping", 0.0, "shaping"),
        )
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None


def _flag(table: dict[str, Any], key: str, where: str) -> bool:
    """``table[key]`` as a bool (default false); anything but true or false is an error."""
    value = table.get(key, False)
    if not isinstance(value, bool):
        raise ScenarioError(f"{where}.{key} must be true or false, got {value!r}")
    return value


def _drive(data: dict[str, Any]) -> Drive:
    """The ``[drive]`` table: a preset (``"ideal"`` by default) with any fields overriding
    it, or a name of your own with every field."""
    tab = dict(_table(data, "drive", {"preset", *PARAMETER_NAMES}))
    name = tab.pop("preset", "ideal")
    if not isinstance(name, str):
        raise ScenarioError(f"drive.preset must be a name (a string), got {name!r}")
    if name in DRIVE_NAMES:
        base = drive_preset(name)
        return base.replace(**tab) if tab else base
    missing = [n for n in PARAMETER_NAMES if n not in tab]
    if missing:
        raise ScenarioError(
            f"drive.preset = {name!r} is not a drive preset ({', '.join(DRIVE_NAMES)}); a "
            f"drive of your own needs every field, missing: {', '.join(missing)}"
        )
    return Drive(preset=name, **tab)


def scenario_from_dict(data: dict[str, Any], source: str = "<dict>") -> Scenario:
    """Build and validate a :class:`Scenario` from the structure of a scenario file.

    Raises
    ------
    ScenarioError
        A key is unknown, a value has the wrong type or range; the message names the
        key and what is allowed, and starts with ``source``.
    """
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: a scenario is a table (dict), got {type(data).__name__}")
    problem = _nesting_problem(data)
    if problem:
        raise ScenarioError(f"{source}: {problem}")
    try:
        return _from_dict(data)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{source}: {exc}") from None


def _from_dict(data: dict[str, Any]) -> Scenario:
    unknown = set(data) - TOP_LEVEL_KEYS
    if unknown:
        raise ScenarioError(
            f"unknown top-level key(s) {sorted(unknown)}; allowed: {sorted(TOP_LEVEL_KEYS)}"
        )
    robot_tab = dict(_table(data, "robot"))
    preset = robot_tab.pop("preset", "thesis")
    try:
        robot = presets.get(preset)
    except ValueError as exc:
        raise ScenarioError(f"robot.preset: {exc}") from None
    if robot_tab:
        fields = {f.name for f in dataclasses.fields(DeltaRobot)}
        bad = set(robot_tab) - fields
        if bad:
            raise ScenarioError(
                f"unknown robot field(s) {sorted(bad)}; allowed: preset, {sorted(fields)}"
            )
        robot = robot.replace(**{k: inf_from_text(v) for k, v in robot_tab.items()})
    plant = _table(data, "plant", {"model", "timestep"})
    ctrl = _table(
        data,
        "controller",
        CONTROLLER_KEYS,
    )
    name = ctrl.get("name", "anftsmc")
    gains = ctrl.get("gains", {})
    if not isinstance(gains, dict):
        raise ScenarioError("[controller.gains] must be a table")
    traj = dict(_table(data, "trajectory"))
    traj_name = traj.pop("name", "circle")
    try:
        trajectory = trajectories.get(traj_name, **traj)
    except ValueError as exc:
        raise ScenarioError(f"trajectory: {exc}") from None
    dist = _table(data, "disturbance", {"thesis_scale", "phase_offset"})
    scale = real(  # NaN and infinity too: `scale > 0` below would drop a NaN silently
        _get_number(dist, "thesis_scale", 1.0, "disturbance"),
        "disturbance.thesis_scale (0 for none)",
        low=0.0,
        error=ScenarioError,
    )
    payload = _table(data, "payload", {"mass", "period", "duty", "phase"})
    mismatch = _table(data, "mismatch", {f.name for f in dataclasses.fields(ModelMismatch)})
    sensor = _table(data, "sensor", {f.name for f in dataclasses.fields(Sensor)})
    sim = _table(data, "simulation", {"duration", "dt", "torque_limit", "initial_error"})
    friction = _table(data, "friction", {f.name for f in dataclasses.fields(Friction)})
    shaping = _table(data, "shaping", {"kind", "frequency", "damping"})
    return Scenario(
        name=_text(data, "name", "custom"),
        description=_text(data, "description", ""),
        robot=robot,
        plant=_enum(PlantKind, plant.get("model", "rigid"), "plant.model"),
        plant_timestep=_get_number(plant, "timestep", 2.5e-4, "plant"),
        controller=build_controller(name, gains),
        controller_name=name,
        controller_model=_enum(ControllerModel, ctrl.get("model", "lumped"), "controller.model"),
        mode=_enum(ControlMode, ctrl.get("mode", "continuous"), "controller.mode"),
        control_period=_get_number(ctrl, "period", 1e-3, "controller"),
        delay_compensation=_enum(
            DelayCompensation,
            ctrl.get("delay_compensation", "none"),
            "controller.delay_compensation",
        ),
        gear_compensation=_flag(ctrl, "gear_compensation", "controller"),
        gear_side_torque=_get_number(ctrl, "gear_side_torque", GEAR_SIDE_TORQUE, "controller"),
        trajectory=trajectory,
        duration=_get_number(sim, "duration", 10.0, "simulation"),
        dt=_get_number(sim, "dt", 1e-3, "simulation"),
        torque_limit=_get_number(sim, "torque_limit", math.inf, "simulation"),
        disturbance=ThesisDisturbance(scale) if scale > 0 else None,
        payload=_payload(payload),
        mismatch=ModelMismatch(**mismatch),
        sensor=Sensor(**sensor),
        drive=_drive(data),
        friction=Friction(**friction) if friction else None,
        shaping=_shaper(shaping),
        initial_error=_vector(
            sim.get("initial_error", (0.0, 0.0, 0.0)), "simulation.initial_error"
        ),
        disturbance_phase=_rows(dist.get("phase_offset"), "disturbance.phase_offset"),
    )


def read_scenario_dict(name_or_path: str | Path = "thesis-circle") -> tuple[dict[str, Any], str]:
    """The TOML dictionary of a built-in scenario or a file, not yet validated, and a
    label of where it came from (for the messages of :func:`scenario_from_dict`).

    Raises
    ------
    ScenarioError
        Unknown name, unreadable file (not a regular file, too large, not UTF-8) or
        not valid TOML, or tables and arrays nested more than :data:`MAX_NESTING` deep.
    """
    text, source = read_scenario_text(name_or_path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError(
            f"{source}: not a usable scenario: tables and arrays nest too deeply to read"
        ) from None
    problem = _nesting_problem(data)
    if problem:
        raise ScenarioError(f"{source}: {problem}")
    return data, source


def load_scenario(name_or_path: str | Path = "thesis-circle") -> Scenario:
    """A built-in scenario by name, or a scenario TOML file by path.

    Raises
    ------
    ScenarioError
        Unknown name, unreadable or malformed file, or invalid contents.
    """
    data, source = read_scenario_dict(name_or_path)
    return scenario_from_dict(data, source)
