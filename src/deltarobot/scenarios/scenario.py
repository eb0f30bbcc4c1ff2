"""The :class:`Scenario` and :class:`Sensor` records, each validated at construction."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from .._validate import checked, integer, is_real, positive, real
from ..control import Controller
from ..disturbances import ModelMismatch, PayloadSquareWave, ThesisDisturbance
from ..drive.model import Drive
from ..dynamics.friction import Friction
from ..errors import ScenarioError
from ..robot import DeltaRobot
from ..shaping import InputShaper
from ..timing import Timing
from ..trajectories import Trajectory
from .controllers import build_controller
from .enums import ControllerModel, ControlMode, DelayCompensation, PlantKind
from .serialise import scenario_to_dict, to_toml

#: the largest sensor seed: the noise generator keeps 32 bits
MAX_SEED = 2**32 - 1
#: N m (link side): the default torque over which the gear compensation moves from one
#: side of the play to the other (``tanh``), a small fraction of the robots' gravity torques
GEAR_SIDE_TORQUE = 0.05


@dataclass(frozen=True)
@checked(
    """
    noise_q        | >= 0         | rad
    noise_dq       | >= 0         | rad/s
    delay          | >= 0         | s
    counts_per_rev | integer >= 0 | –
    seed           | integer >= 0 | –
    """,
    label="sensor.{field}",
    error=ScenarioError,
)
class Sensor:
    """Measurement chain of a sampled controller.

    noise_q [rad] and noise_dq [rad/s]: standard deviations of white noise on the
    measured angles and rates; counts_per_rev: encoder resolution (0 for none);
    delay [s]: a whole number of control periods; seed: of the noise generator, an
    integer in [0, 2³² − 1] (each its own noise).
    """

    noise_q: float = 0.0
    noise_dq: float = 0.0
    counts_per_rev: int = 0
    delay: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        # the kernels' generator (numba's Mersenne Twister) takes a 32-bit seed: a larger
        # one would alias a smaller one's noise, so it is refused, not folded
        integer(self.seed, "sensor.seed", low=0, high=MAX_SEED, error=ScenarioError)

    @property
    def active(self) -> bool:
        """Whether the chain changes the measurement at all."""
        return bool(self.noise_q or self.noise_dq or self.counts_per_rev or self.delay)


#: what a controller needs to run (docs/controllers.md: a controller in plain Python)
CONTROLLER_PROTOCOL = ("n_states", "initial_state", "output", "state_derivative")


@dataclass(frozen=True)
class Scenario:
    """One closed-loop experiment, fully specified. Vary it with :func:`dataclasses.replace`.

    ``drive`` is each joint's drive chain (``[drive]``; the ideal one, torque mode, by
    default); a real drive is digital, so it needs ``mode = SAMPLED``.
    ``torque_limit`` is the scenario's own actuator limit, kept as given;
    :attr:`effective_torque_limit` is the one that acts (the tighter of it and the
    robot's). :attr:`timing` is the loop's time grid.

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
    delay_compensation: DelayCompensation = DelayCompensation.NONE
    gear_compensation: bool = False
    gear_side_torque: float = GEAR_SIDE_TORQUE
    shaping: InputShaper | None = None
    duration: float = 10.0
    dt: float = 1e-3
    disturbance: ThesisDisturbance | None = field(default_factory=ThesisDisturbance)
    payload: PayloadSquareWave | None = None
    mismatch: ModelMismatch = field(default_factory=ModelMismatch)
    sensor: Sensor = field(default_factory=Sensor)
    drive: Drive = field(default_factory=Drive)
    friction: Friction | None = None
    initial_error: tuple[float, float, float] = (0.0, 0.0, 0.0)
    disturbance_phase: tuple[tuple[float, ...], ...] | None = None
    torque_limit: float = math.inf
    plant_timestep: float = 2.5e-4
    description: str = ""
    controller_name: str = "custom"

    def __post_init__(self) -> None:
        self._check_types()
        for key, name in (
            ("duration", "simulation.duration"),
            ("dt", "simulation.dt"),
            ("control_period", "controller.period"),
            ("plant_timestep", "plant.timestep"),
        ):
            value = positive(getattr(self, key), name, unit="s", error=ScenarioError)
            object.__setattr__(self, key, value)
        err = tuple(self.initial_error)
        if len(err) != 3 or not all(is_real(v) and math.isfinite(v) for v in err):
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
        limit = real(
            self.torque_limit,
            "simulation.torque_limit",
            low=0.0,
            low_open=True,
            unit="N m",
            allow_inf=True,
            error=ScenarioError,
        )
        object.__setattr__(self, "torque_limit", limit)
        if not isinstance(self.drive, Drive):
            raise ScenarioError(f"drive must be a deltarobot.Drive, got {self.drive!r}")
        if not self.drive.ideal and self.mode is not ControlMode.SAMPLED:
            raise ScenarioError(
                f"drive.preset = {self.drive.preset!r} is a digital drive: its position "
                "controller runs at the control period, so set controller.mode = 'sampled' "
                "(and controller.period), or drive.preset = 'ideal' for torque mode"
            )
        notch = self.drive.notch_frequency
        if not self.drive.ideal and notch > 0 and not notch < 0.5 / self.control_period:
            raise ScenarioError(
                f"drive.notch_frequency = {notch:g} Hz must be below half the control rate, "
                f"{0.5 / self.control_period:g} Hz (controller.period = {self.control_period:g} s)"
            )
        if not isinstance(self.gear_compensation, bool):
            got = self.gear_compensation
            raise ScenarioError(f"controller.gear_compensation must be true or false, got {got!r}")
        if self.gear_compensation and self.drive.ideal:
            raise ScenarioError(
                "controller.gear_compensation takes the gear's deflection off a drive's motor "
                "encoder; this scenario has no drive (drive.preset = 'ideal'): name a drive "
                "preset or set gear_compensation = false"
            )
        side = positive(
            self.gear_side_torque, "controller.gear_side_torque", unit="N m", error=ScenarioError
        )
        if side != GEAR_SIDE_TORQUE and not self.gear_compensation:
            raise ScenarioError(
                f"controller.gear_side_torque = {side:g} N m shapes the gear compensation, "
                "which this scenario does not use: set gear_compensation = true, or leave "
                f"gear_side_torque at its default {GEAR_SIDE_TORQUE:g} N m"
            )
        object.__setattr__(self, "gear_side_torque", side)
        sampled_only = getattr(self.controller, "sampled_only", False)
        if sampled_only and self.mode is not ControlMode.SAMPLED:
            raise ScenarioError(
                f"controller {self.controller_name!r} is a sampled controller (it differences "
                "its measurements over the control period): set controller.mode = 'sampled' "
                "and controller.period"
            )
        if (
            self.mode is ControlMode.CONTINUOUS
            and self.sensor.active
            and self.plant is not PlantKind.MUJOCO
        ):
            raise ScenarioError(
                "sensor noise, quantisation and delay act on a sampled controller: set "
                "controller.mode = 'sampled' or remove the [sensor] settings"
            )
        object.__setattr__(self, "_timing", self._build_timing())

    def _check_types(self) -> None:
        """The fields' types: a plain ScenarioError here rather than an AttributeError deep
        in the simulator. An enum field also takes its TOML spelling (``"rigid"``)."""
        for key, label in (("name", "name"), ("description", "description")):
            value = getattr(self, key)
            if not isinstance(value, str):
                raise ScenarioError(f"{label} must be a string, got {value!r}")
            try:  # a byte that is not UTF-8 on the command line arrives as a lone surrogate
                value.encode("utf-8")
            except UnicodeEncodeError as exc:
                raise ScenarioError(
                    f"{label} must be UTF-8 text, got {value!r} (character {exc.start} is not)"
                ) from None
        if not isinstance(self.controller_name, str):
            raise ScenarioError(f"controller_name must be a string, got {self.controller_name!r}")
        for key, cls, label in _ENUM_FIELDS:
            value = getattr(self, key)
            if not isinstance(value, cls):
                try:
                    value = cls(value)
                except (TypeError, ValueError):
                    allowed = ", ".join(f"{cls.__name__}.{m.name} ({m.value!r})" for m in cls)
                    raise ScenarioError(
                        f"{label} ({key}) must be one of {allowed}, got {value!r}"
                    ) from None
                object.__setattr__(self, key, value)
        missing = [a for a in CONTROLLER_PROTOCOL if not hasattr(self.controller, a)]
        if missing:
            raise ScenarioError(
                "controller must be a Controller (an object with n_states, initial_state(), "
                f"output(...) and state_derivative(...)), got {self.controller!r}: it has no "
                + ", ".join(missing)
            )
        for key, cls, optional in _RECORD_FIELDS:
            value = getattr(self, key)
            if not (isinstance(value, cls) or (optional and value is None)):
                what = f"a {cls.__name__}" + (" or None" if optional else "")
                raise ScenarioError(f"{key} must be {what}, got {value!r}")

    def _build_timing(self) -> Timing:
        sampled = self.mode is ControlMode.SAMPLED
        grid = Timing.build(  # the analytic plants' grid; checked on MuJoCo too (--plant rigid)
            self.duration,
            self.dt,
            sampled=sampled,
            control_period=self.control_period,
            delay=self.sensor.delay,
            step_name="simulation.dt",
        )
        if self.plant is not PlantKind.MUJOCO:
            return grid
        # MuJoCo: the loop steps at the physics step and the controller is necessarily
        # sampled: at every physics step if continuous elsewhere, else every control period
        return Timing.build(
            self.duration,
            self.plant_timestep,
            sampled=True,
            control_period=self.control_period if sampled else self.plant_timestep,
            delay=self.sensor.delay,
            step_name="plant.timestep",
        )

    @property
    def timing(self) -> Timing:
        """The loop's time grid: steps of ``dt`` on the analytic plants, of
        ``plant_timestep`` on MuJoCo."""
        timing: Timing = self.__dict__["_timing"]
        return timing

    @property
    def effective_torque_limit(self) -> float:
        """The actuator limit that acts [N m]: the tighter of the scenario's and the robot's."""
        return min(self.torque_limit, self.robot.torque_limit)

    @property
    def n_steps(self) -> int:
        """Number of integration steps of the analytic plants (``duration / dt``)."""
        return round(self.duration / self.dt)

    @property
    def control_ratio(self) -> int:
        """Control period in integration steps ``dt`` (1 for a continuous controller)."""
        return round(self.control_period / self.dt) if self.mode is ControlMode.SAMPLED else 1

    def with_controller(self, name: str, **gains: Any) -> Scenario:
        """The same scenario with the built-in controller ``name`` and gain overrides."""
        return dataclasses.replace(
            self, controller=build_controller(name, gains), controller_name=name
        )

    def to_dict(self) -> dict[str, Any]:
        """A dictionary that :func:`scenario_from_dict` turns back into this scenario."""
        return scenario_to_dict(self)

    def to_toml(self) -> str:
        """The scenario as TOML text."""
        return to_toml(self.to_dict())


_ENUM_FIELDS: tuple[tuple[str, type[Enum], str], ...] = (
    ("plant", PlantKind, "plant.model"),
    ("controller_model", ControllerModel, "controller.model"),
    ("mode", ControlMode, "controller.mode"),
    ("delay_compensation", DelayCompensation, "controller.delay_compensation"),
)
_RECORD_FIELDS: tuple[tuple[str, type, bool], ...] = (
    ("robot", DeltaRobot, False),
    ("sensor", Sensor, False),
    ("shaping", InputShaper, True),
    ("mismatch", ModelMismatch, False),
    ("disturbance", ThesisDisturbance, True),
    ("payload", PayloadSquareWave, True),
    ("friction", Friction, True),
)
