"""Scenarios: everything one simulation needs, as a frozen dataclass and as TOML.

A scenario file has these tables (every key optional except where noted; see
docs/scenarios.md and the built-in files for examples):

.. code-block:: toml

    name = "thesis-circle"
    description = "..."
    [robot]        preset = "thesis"; any DeltaRobot field overrides the preset
    [plant]        model = "rigid" | "lumped" | "mujoco"; timestep (mujoco) [s]
    [controller]   name = one of deltarobot.control.NAMES; model = "lumped" |
                   "lumped-frozen" | "rigid"; mode = "continuous" | "sampled";
                   period [s]; [controller.gains] overrides fields of the gain set
    [trajectory]   name = one of deltarobot.trajectories.NAMES; other keys are its fields
    [disturbance]  thesis_scale (factor on §5.8's τ_d, 0 for none); phase_offset, 3 rows
                   of one offset per sinusoid [rad] added to its phase
    [payload]      mass [kg], period [s], duty, phase
    [mismatch]     mass_scale, inertia_scale, damping_scale, payload [kg] (the plant
                   differs from the controller's nominal model by these)
    [sensor]       noise_q [rad], noise_dq [rad/s], counts_per_rev, delay [s], seed
    [friction]     the plant's joint friction (deltarobot.dynamics.Friction fields), which
                   the controller's model does not know
    [simulation]   duration [s], dt [s], torque_limit [N m], initial_error (3 joint
                   errors [rad]: the robot starts at rest that far off the path)
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from enum import Enum
from importlib import resources
from pathlib import Path
from typing import Any

import tomli_w

from .. import control, presets, trajectories
from ..control import CompiledController, Controller
from ..disturbances import ModelMismatch, PayloadSquareWave, ThesisDisturbance
from ..dynamics.friction import Friction
from ..errors import ScenarioError
from ..robot import DeltaRobot
from ..trajectories import Trajectory


class PlantKind(Enum):
    """Which model plays the robot."""

    RIGID = "rigid"
    LUMPED = "lumped"
    MUJOCO = "mujoco"


class ControllerModel(Enum):
    """Which model the controller uses for M0, C0, G0."""

    LUMPED = "lumped"
    LUMPED_FROZEN = "lumped-frozen"  # appendix D: frozen at the first reference pose
    RIGID = "rigid"


class ControlMode(Enum):
    """How the control law is run (see :mod:`deltarobot.sim`)."""

    CONTINUOUS = "continuous"
    SAMPLED = "sampled"


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@dataclass(frozen=True)
class Sensor:
    """Measurement chain of a sampled controller.

    noise_q [rad] and noise_dq [rad/s]: standard deviations of white noise on the
    measured angles and rates; counts_per_rev: encoder resolution (0 for none);
    delay [s]: a whole number of control periods; seed: of the noise generator.
    """

    noise_q: float = 0.0
    noise_dq: float = 0.0
    counts_per_rev: int = 0
    delay: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("noise_q", "noise_dq", "delay"):
            value = getattr(self, name)
            if not (_is_number(value) and math.isfinite(value) and value >= 0):
                raise ScenarioError(f"sensor.{name} must be a finite number >= 0, got {value!r}")
        for name in ("counts_per_rev", "seed"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
                raise ScenarioError(f"sensor.{name} must be an integer >= 0, got {value!r}")

    @property
    def active(self) -> bool:
        """Whether the chain changes the measurement at all."""
        return bool(self.noise_q or self.noise_dq or self.counts_per_rev or self.delay)


@dataclass(frozen=True)
class Scenario:
    """One closed-loop experiment, fully specified. Vary it with :func:`dataclasses.replace`.

    Raises
    ------
    ScenarioError
        An inconsistent combination, e.g. a sampling period that is not a whole
        number of steps, or sensor effects on a continuous controller.
    """

    name: str
    robot: DeltaRobot
    controller: Controller
    trajectory: Trajectory
    plant: PlantKind = PlantKind.RIGID
    controller_model: ControllerModel = ControllerModel.LUMPED
    mode: ControlMode = ControlMode.CONTINUOUS
    control_period: float = 1e-3
    duration: float = 10.0
    dt: float = 1e-3
    disturbance: ThesisDisturbance | None = field(default_factory=ThesisDisturbance)
    payload: PayloadSquareWave | None = None
    mismatch: ModelMismatch = field(default_factory=ModelMismatch)
    sensor: Sensor = field(default_factory=Sensor)
    friction: Friction | None = None
    initial_error: tuple[float, float, float] = (0.0, 0.0, 0.0)
    disturbance_phase: tuple[tuple[float, ...], ...] | None = None
    torque_limit: float = math.inf
    plant_timestep: float = 2.5e-4
    description: str = ""
    controller_name: str = "custom"

    def __post_init__(self) -> None:
        for key in ("duration", "dt", "control_period", "plant_timestep"):
            value = getattr(self, key)
            if not (_is_number(value) and math.isfinite(value) and value > 0):
                raise ScenarioError(f"{key} must be a finite number > 0 s, got {value!r}")
        err = tuple(self.initial_error)
        if len(err) != 3 or not all(_is_number(v) and math.isfinite(v) for v in err):
            raise ScenarioError(
                f"simulation.initial_error must be 3 finite joint errors [rad], got {err!r}"
            )
        object.__setattr__(self, "initial_error", tuple(float(v) for v in err))
        if self.disturbance_phase is not None:
            rows = tuple(tuple(float(v) for v in row) for row in self.disturbance_phase)
            k = len(rows[0]) if rows else 0
            if len(rows) != 3 or k == 0 or any(len(r) != k for r in rows):
                raise ScenarioError(
                    "disturbance.phase_offset must be 3 rows (joints) of one offset per "
                    f"sinusoid [rad], got {self.disturbance_phase!r}"
                )
            object.__setattr__(self, "disturbance_phase", rows)
        if not (_is_number(self.torque_limit) and self.torque_limit > 0):
            raise ScenarioError(f"torque_limit must be > 0 N m, got {self.torque_limit!r}")
        # the actuator limit is the tighter of the robot's and the scenario's
        object.__setattr__(self, "torque_limit", min(self.torque_limit, self.robot.torque_limit))
        if self.plant is PlantKind.MUJOCO:
            steps = self.duration / self.plant_timestep
            if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
                raise ScenarioError(
                    f"duration {self.duration} s is not a whole number of MuJoCo physics steps "
                    f"plant.timestep = {self.plant_timestep} s (the controller runs at that rate)"
                )

        steps = self.duration / self.dt
        if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
            raise ScenarioError(
                f"duration {self.duration} s is not a whole number of steps dt = {self.dt} s"
            )
        if self.mode is ControlMode.SAMPLED:
            ratio = self.control_period / self.dt
            if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
                raise ScenarioError(
                    f"controller.period {self.control_period} s must be a whole multiple of "
                    f"the step dt = {self.dt} s (e.g. {self.dt}, {2 * self.dt}, ...)"
                )
        elif self.sensor.active and self.plant is not PlantKind.MUJOCO:
            raise ScenarioError(
                "sensor noise, quantisation and delay act on a sampled controller: set "
                "controller.mode = 'sampled' or remove the [sensor] settings"
            )
        if self.sensor.delay:
            periods = self.sensor.delay / self.control_period
            if abs(periods - round(periods)) > 1e-9:
                raise ScenarioError(
                    f"sensor.delay {self.sensor.delay} s must be a whole number of control "
                    f"periods ({self.control_period} s)"
                )

    @property
    def n_steps(self) -> int:
        """Number of integration steps."""
        return round(self.duration / self.dt)

    @property
    def control_ratio(self) -> int:
        """Control period in integration steps (1 for a continuous controller)."""
        return round(self.control_period / self.dt) if self.mode is ControlMode.SAMPLED else 1

    def with_controller(self, name: str, **gains: Any) -> Scenario:
        """The same scenario with the built-in controller ``name`` and gain overrides."""
        return dataclasses.replace(
            self, controller=build_controller(name, gains), controller_name=name
        )

    def to_dict(self) -> dict[str, Any]:
        """A dictionary that :func:`scenario_from_dict` turns back into this scenario."""
        robot = {k: v for k, v in dataclasses.asdict(self.robot).items() if v is not None}
        robot = {
            k: ("inf" if isinstance(v, float) and math.isinf(v) else v) for k, v in robot.items()
        }
        gains = getattr(self.controller, "gains", None)
        ctrl: dict[str, Any] = {
            "name": self.controller_name,
            "model": self.controller_model.value,
            "mode": self.mode.value,
            "period": self.control_period,
        }
        if gains is not None and dataclasses.is_dataclass(gains) and not isinstance(gains, type):
            ctrl["gains"] = _plain(dataclasses.asdict(gains))
        out: dict[str, Any] = {
            "name": self.name,
            "description": self.description,
            "robot": robot,
            "plant": {"model": self.plant.value, "timestep": self.plant_timestep},
            "controller": ctrl,
            "trajectory": {
                "name": trajectories.name_of(self.trajectory),
                **_plain(dataclasses.asdict(self.trajectory)),  # type: ignore[call-overload]
            },
            "disturbance": {
                "thesis_scale": self.disturbance.scale if self.disturbance else 0.0,
                **(
                    {"phase_offset": [list(r) for r in self.disturbance_phase]}
                    if self.disturbance_phase
                    else {}
                ),
            },
            "mismatch": dataclasses.asdict(self.mismatch),
            "sensor": dataclasses.asdict(self.sensor),
            "simulation": {
                **({"initial_error": list(self.initial_error)} if any(self.initial_error) else {}),
                "duration": self.duration,
                "dt": self.dt,
                "torque_limit": "inf" if math.isinf(self.torque_limit) else self.torque_limit,
            },
        }
        if self.payload is not None:
            out["payload"] = dataclasses.asdict(self.payload)
        if self.friction is not None:
            out["friction"] = _plain(dataclasses.asdict(self.friction))
        return out

    def to_toml(self) -> str:
        """The scenario as TOML text."""
        return tomli_w.dumps(self.to_dict())


def _plain(value: Any) -> Any:
    if isinstance(value, Enum):
        return value.name.lower() if not isinstance(value.value, str) else value.value
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items() if v is not None}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return value


# --- building from dictionaries ---------------------------------------------------------

_TABLES = {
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
}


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


def _float(value: Any) -> Any:
    return math.inf if value == "inf" else value


def _vector(value: Any, key: str) -> tuple[float, float, float]:
    if not (isinstance(value, list | tuple) and len(value) == 3 and all(map(_is_number, value))):
        raise ScenarioError(f"{key} must be a list of 3 numbers [rad], got {value!r}")
    return (float(value[0]), float(value[1]), float(value[2]))


def _rows(value: Any, key: str) -> tuple[tuple[float, ...], ...] | None:
    if value is None:
        return None
    if not (
        isinstance(value, list)
        and all(isinstance(r, list) and all(map(_is_number, r)) for r in value)
    ):
        raise ScenarioError(f"{key} must be a list of 3 lists of numbers [rad], got {value!r}")
    return tuple(tuple(float(v) for v in r) for r in value)


def _get_number(table: dict[str, Any], key: str, default: float, where: str) -> float:
    """``table[key]`` as a float; ``"inf"`` is infinity; other strings and bools are errors."""
    value = _float(table.get(key, default))
    if not _is_number(value):
        raise ScenarioError(f"{where}.{key} must be a number, got {value!r}")
    return float(value)


def build_controller(name: str, gains: dict[str, Any] | None = None) -> CompiledController:
    """Built-in controller ``name`` with ``gains`` overriding fields of its gain set.

    Raises
    ------
    ScenarioError
        Unknown controller or gain name, or a gain value that is not allowed.
    """
    try:
        ctrl = control.get(name)
    except ValueError as exc:
        raise ScenarioError(f"controller.name: {exc}") from None
    if not gains:
        return ctrl
    fields = {f.name: f for f in dataclasses.fields(ctrl.gains)}
    unknown = set(gains) - set(fields)
    if unknown:
        raise ScenarioError(
            f"unknown gain(s) {sorted(unknown)} for controller {name!r}; allowed: {sorted(fields)}"
        )
    values = dict(gains)
    for key in ("switching", "e2_switching"):
        if isinstance(values.get(key), dict):
            values[key] = _switching(values[key], f"controller.gains.{key}")
    try:
        new_gains = dataclasses.replace(ctrl.gains, **values)
        return type(ctrl)(new_gains, **_controller_options(ctrl))
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"controller.gains for {name!r}: {exc}") from None


def _switching(table: dict[str, Any], key: str) -> control.Switching:
    """A :class:`~deltarobot.control.Switching` from ``{kind = "tanh", parameter = ε}``."""
    unknown = set(table) - {"kind", "parameter"}
    if unknown:
        raise ScenarioError(f"unknown key(s) {sorted(unknown)} in {key}; allowed: kind, parameter")
    kinds = [k.name.lower() for k in control.SwitchingKind]
    kind = str(table.get("kind", "")).lower()
    if kind not in kinds:
        raise ScenarioError(f"{key}.kind = {table.get('kind')!r}; choose one of {', '.join(kinds)}")
    try:
        return control.Switching(control.SwitchingKind[kind.upper()], table.get("parameter", 0.0))
    except ValueError as exc:
        raise ScenarioError(f"{key}: {exc}") from None


def _controller_options(ctrl: CompiledController) -> dict[str, Any]:
    adaptation = getattr(ctrl, "adaptation", None)
    return {} if adaptation is None else {"adaptation": adaptation}


def scenario_from_dict(data: dict[str, Any], source: str = "<dict>") -> Scenario:
    """Build and validate a :class:`Scenario` from the structure of a scenario file.

    Raises
    ------
    ScenarioError
        A key is unknown, a value has the wrong type or range; the message names the
        key and what is allowed, and starts with ``source``.
    """
    try:
        return _from_dict(data)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{source}: {exc}") from None


def _from_dict(data: dict[str, Any]) -> Scenario:
    unknown = set(data) - _TABLES
    if unknown:
        raise ScenarioError(
            f"unknown top-level key(s) {sorted(unknown)}; allowed: {sorted(_TABLES)}"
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
        robot = robot.replace(**{k: _float(v) for k, v in robot_tab.items()})
    plant = _table(data, "plant", {"model", "timestep"})
    ctrl = _table(data, "controller", {"name", "model", "mode", "period", "gains"})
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
    scale = _get_number(dist, "thesis_scale", 1.0, "disturbance")
    if scale < 0:
        raise ScenarioError(f"disturbance.thesis_scale must be >= 0 (0 for none), got {scale!r}")
    payload = _table(data, "payload", {"mass", "period", "duty", "phase"})
    mismatch = _table(data, "mismatch", {f.name for f in dataclasses.fields(ModelMismatch)})
    sensor = _table(data, "sensor", {f.name for f in dataclasses.fields(Sensor)})
    sim = _table(data, "simulation", {"duration", "dt", "torque_limit", "initial_error"})
    friction = _table(data, "friction", {f.name for f in dataclasses.fields(Friction)})
    return Scenario(
        name=str(data.get("name", "custom")),
        description=str(data.get("description", "")),
        robot=robot,
        plant=_enum(PlantKind, plant.get("model", "rigid"), "plant.model"),
        plant_timestep=_get_number(plant, "timestep", 2.5e-4, "plant"),
        controller=build_controller(name, gains),
        controller_name=name,
        controller_model=_enum(ControllerModel, ctrl.get("model", "lumped"), "controller.model"),
        mode=_enum(ControlMode, ctrl.get("mode", "continuous"), "controller.mode"),
        control_period=_get_number(ctrl, "period", 1e-3, "controller"),
        trajectory=trajectory,
        duration=_get_number(sim, "duration", 10.0, "simulation"),
        dt=_get_number(sim, "dt", 1e-3, "simulation"),
        torque_limit=_get_number(sim, "torque_limit", math.inf, "simulation"),
        disturbance=ThesisDisturbance(scale) if scale > 0 else None,
        payload=PayloadSquareWave(**payload) if payload else None,
        mismatch=ModelMismatch(**mismatch),
        sensor=Sensor(**sensor),
        friction=Friction(**friction) if friction else None,
        initial_error=_vector(
            sim.get("initial_error", (0.0, 0.0, 0.0)), "simulation.initial_error"
        ),
        disturbance_phase=_rows(dist.get("phase_offset"), "disturbance.phase_offset"),
    )


# --- files and built-ins ----------------------------------------------------------------


def builtin_names() -> tuple[str, ...]:
    """Names of the scenarios shipped with the package."""
    files = resources.files(__package__).joinpath("builtin")
    return tuple(sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".toml")))


def load_scenario(name_or_path: str | Path = "thesis-circle") -> Scenario:
    """A built-in scenario by name, or a scenario TOML file by path.

    Raises
    ------
    ScenarioError
        Unknown name, unreadable or malformed file, or invalid contents.
    """
    text, source = _read(name_or_path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML: {exc}") from None
    return scenario_from_dict(data, source)


def _read(name_or_path: str | Path) -> tuple[str, str]:
    key = str(name_or_path)
    if key in builtin_names():
        path = resources.files(__package__).joinpath("builtin", f"{key}.toml")
        return path.read_text(), f"built-in scenario {key!r}"
    path = Path(key)
    if path.suffix == ".toml" or path.exists():
        try:
            return path.read_text(), str(path)
        except OSError as exc:
            raise ScenarioError(f"cannot read scenario file {path}: {exc.strerror}") from None
    raise ScenarioError(
        f"no scenario {key!r}: not a file and not a built-in ({', '.join(builtin_names())})"
    )
