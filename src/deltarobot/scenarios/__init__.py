"""Scenarios in TOML: the record, the built-in files, loading, saving and overrides.

Modules: :mod:`.enums` (the named choices), :mod:`.scenario` (:class:`Scenario`,
:class:`Sensor`, validated), :mod:`.serialise` (to a TOML dictionary), :mod:`.parse`
(from one, and from files), :mod:`.controllers` (built-in controllers with gain
overrides), :mod:`.builtin` (the shipped files), :mod:`.overrides` (``--set``).
"""

from .builtin import builtin_names
from .controllers import build_controller
from .enums import ControllerModel, ControlMode, DelayCompensation, PlantKind
from .overrides import apply_overrides, load_with_overrides, switch_controller
from .parse import load_scenario, read_scenario_dict, scenario_from_dict
from .scenario import Scenario, Sensor

__all__ = [
    "ControlMode",
    "ControllerModel",
    "DelayCompensation",
    "PlantKind",
    "Scenario",
    "Sensor",
    "apply_overrides",
    "build_controller",
    "builtin_names",
    "load_scenario",
    "load_with_overrides",
    "read_scenario_dict",
    "scenario_from_dict",
    "switch_controller",
]
