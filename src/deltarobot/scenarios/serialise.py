"""A scenario as the dictionary of its TOML file (:func:`scenario_to_dict`), and as TOML.

The dictionary is what :func:`~deltarobot.scenarios.scenario_from_dict` reads back; every
field is written as given (``torque_limit`` too: the robot's own limit is applied by
``Scenario.effective_torque_limit``, not written into the scenario's). A real drive is
written with its preset and every field (the ideal one, the default, not at all), the
gear compensation's side torque only when it is not the default.
"""

from __future__ import annotations

import dataclasses
from enum import Enum
from typing import Any

import tomli_w

from .. import trajectories
from ..run_folder import inf_as_text


def plain(value: Any) -> Any:
    """``value`` with enums as their names, None dropped, tuples as lists, ±inf as "inf"."""
    if isinstance(value, Enum):
        return value.name.lower() if not isinstance(value.value, str) else value.value
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items() if v is not None}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return inf_as_text(value)


def _default(sc: Any, name: str) -> Any:
    """The default of the dataclass field ``name`` of ``sc``."""
    return next(f.default for f in dataclasses.fields(sc) if f.name == name)


def scenario_to_dict(sc: Any) -> dict[str, Any]:
    """The TOML dictionary of the :class:`~deltarobot.scenarios.Scenario` ``sc``."""
    robot = plain(dataclasses.asdict(sc.robot))
    gains = getattr(sc.controller, "gains", None)
    ctrl: dict[str, Any] = {
        "name": sc.controller_name,
        "model": sc.controller_model.value,
        "mode": sc.mode.value,
        "period": sc.control_period,
        "delay_compensation": sc.delay_compensation.value,
        "gear_compensation": sc.gear_compensation,
    }
    if sc.gear_side_torque != _default(sc, "gear_side_torque"):
        # written when changed, so that files and study definitions from before the key
        # read the same
        ctrl["gear_side_torque"] = sc.gear_side_torque
    if gains is not None and dataclasses.is_dataclass(gains) and not isinstance(gains, type):
        ctrl["gains"] = plain(dataclasses.asdict(gains))
    out: dict[str, Any] = {
        "name": sc.name,
        "description": sc.description,
        "robot": robot,
        "plant": {"model": sc.plant.value, "timestep": sc.plant_timestep},
        "controller": ctrl,
        "trajectory": {
            "name": trajectories.name_of(sc.trajectory),
            **plain(dataclasses.asdict(sc.trajectory)),
        },
        "disturbance": {
            "thesis_scale": sc.disturbance.scale if sc.disturbance else 0.0,
            **(
                {"phase_offset": [list(r) for r in sc.disturbance_phase]}
                if sc.disturbance_phase
                else {}
            ),
        },
        "mismatch": dataclasses.asdict(sc.mismatch),
        "sensor": dataclasses.asdict(sc.sensor),
        "simulation": {
            **({"initial_error": list(sc.initial_error)} if any(sc.initial_error) else {}),
            "duration": sc.duration,
            "dt": sc.dt,
            "torque_limit": plain(sc.torque_limit),
        },
    }
    if sc.payload is not None:
        out["payload"] = dataclasses.asdict(sc.payload)
    if sc.friction is not None:
        out["friction"] = plain(dataclasses.asdict(sc.friction))
    if sc.shaping is not None:
        sh = sc.shaping
        out["shaping"] = {"kind": sh.kind.value, "frequency": sh.frequency, "damping": sh.damping}
    if not sc.drive.ideal:  # every field: the file runs the same drive if a preset changes
        out["drive"] = dataclasses.asdict(sc.drive)
    return out


def to_toml(data: dict[str, Any]) -> str:
    """A scenario dictionary as TOML text."""
    return tomli_w.dumps(data)
