"""Scenarios in TOML: the schema, the built-in files and loading."""

from .schema import (
    ControllerModel,
    ControlMode,
    PlantKind,
    Scenario,
    Sensor,
    build_controller,
    builtin_names,
    load_scenario,
    scenario_from_dict,
)

__all__ = [
    "ControlMode",
    "ControllerModel",
    "PlantKind",
    "Scenario",
    "Sensor",
    "build_controller",
    "builtin_names",
    "load_scenario",
    "scenario_from_dict",
]
