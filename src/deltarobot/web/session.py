"""What the live page sends, turned into a scenario: the selection, the gain sliders.

Every value from the page goes into the scenario's TOML dictionary before validation
(:func:`deltarobot.scenarios.load_with_overrides`), so a bad value gets the same error
as in a file, naming the key, the value and what is allowed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .. import control, trajectories
from ..control import Switching
from ..errors import ScenarioError
from ..scenarios import Scenario, builtin_names, load_with_overrides
from ..scenarios.overrides import parse_value
from ..trajectories.registry import name_of

#: the key of the switching function's parameter (ε of tanh, Φ, c) among the gains
SWITCHING_KEY = "switching.parameter"
#: a gain slider spans its default value times and divided by this
SLIDER_SPAN = 10.0


@dataclass(frozen=True)
class Selection:
    """The live page's choices: scenario (a built-in name or a TOML path), controller
    and trajectory names (None: the scenario's), duration [s] and gains, each value a
    number, a list or a text to be read as a TOML value (``"400"``, ``"[1, 2, 3]"``)."""

    scenario: str
    controller: str | None = None
    trajectory: str | None = None
    duration: Any = None
    gains: Mapping[str, Any] = field(default_factory=dict)


def _value(value: Any) -> Any:
    return parse_value(value.strip()) if isinstance(value, str) else value


def _values(sel: Selection, trajectory: str | None) -> dict[str, Any]:
    """The dotted-key changes of ``sel`` other than gains; a trajectory only when it is not
    ``trajectory`` already (so the file's trajectory parameters are kept)."""
    values: dict[str, Any] = {}
    if sel.trajectory and sel.trajectory != trajectory:
        values["trajectory"] = {"name": sel.trajectory}
    if sel.duration not in (None, ""):
        values["simulation.duration"] = _value(sel.duration)
    return values


def _trajectory_name(sc: Scenario) -> str | None:
    try:
        return name_of(sc.trajectory)
    except ValueError:
        return None


def _gains_of(sc: Scenario) -> Any:
    gains = getattr(sc.controller, "gains", None)
    if gains is None or not dataclasses.is_dataclass(gains):
        raise ScenarioError(
            f"controller {sc.controller_name!r} has no gain set the live page can change"
        )
    return gains


def _gain_values(given: Mapping[str, Any], current: Any) -> dict[str, Any]:
    """The page's gains as ``[controller.gains]`` values: texts read as TOML, a number for
    a per-joint gain repeated for every joint, ``switching.parameter`` with the kind of
    ``current`` (the controller's gain set)."""
    fields = {f.name: getattr(current, f.name) for f in dataclasses.fields(current)}
    gains: dict[str, Any] = {}
    for key, raw in given.items():
        value = _value(raw)
        if key == SWITCHING_KEY and isinstance(fields.get("switching"), Switching):
            kind = fields["switching"].kind.name.lower()
            gains["switching"] = {"kind": kind, "parameter": value}
        elif isinstance(fields.get(key), tuple) and isinstance(value, int | float):
            gains[key] = [value] * len(fields[key])  # one slider for every joint
        else:
            gains[key] = value
    return gains


def build_scenario(sel: Selection) -> Scenario:
    """The scenario the page describes (without gains: those of the file, or of the
    controller's named gain set).

    Raises
    ------
    ScenarioError
        A bad name or value, with the schema's message.
    """
    controller = sel.controller or None
    sc, _ = load_with_overrides(sel.scenario, controller=controller)
    values = _values(sel, _trajectory_name(sc))
    if sel.gains:
        values["controller.gains"] = _gain_values(sel.gains, _gains_of(sc))
    if not values:
        return sc
    sc, _ = load_with_overrides(sel.scenario, controller=controller, values=values)
    return sc


def _slider(key: str, label: str, value: Any, text: str | None = None) -> dict[str, Any]:
    """One gain control: a log slider from value/SPAN to value*SPAN when value > 0."""
    number = value if isinstance(value, int | float) else None
    spec: dict[str, Any] = {"key": key, "label": label, "text": text or f"{value:.6g}"}
    if number is not None and math.isfinite(number) and number > 0:
        spec |= {"value": number, "min": number / SLIDER_SPAN, "max": number * SLIDER_SPAN}
    return spec


def gain_controls(sc: Scenario) -> list[dict[str, Any]]:
    """The gain controls of ``sc``'s controller: ``key``, ``label``, ``text`` (the value
    as the page shows it), and ``value``, ``min``, ``max`` for a log slider where the
    value is positive. A per-joint gain with equal joints gets one slider."""
    gains = _gains_of(sc)
    out = []
    for f in dataclasses.fields(gains):
        value = getattr(gains, f.name)
        if isinstance(value, Switching):
            kind = value.kind.name.lower()
            if kind != "sign":
                out.append(_slider(SWITCHING_KEY, f"switching {kind} parameter", value.parameter))
        elif isinstance(value, tuple):
            if len(set(value)) == 1:
                out.append(_slider(f.name, f"{f.name} (every joint)", value[0]))
            else:
                text = "[" + ", ".join(f"{v:.6g}" for v in value) + "]"
                out.append(_slider(f.name, f"{f.name} (per joint)", None, text))
        elif isinstance(value, int | float) and not isinstance(value, bool):
            out.append(_slider(f.name, f.name, float(value)))
    return out


def form(sel: Selection) -> dict[str, Any]:
    """The page's form for ``sel`` with the scenario's defaults filled in."""
    sc = build_scenario(dataclasses.replace(sel, gains={}))
    return {
        "scenario": sel.scenario,
        "controller": sc.controller_name,
        "trajectory": _trajectory_name(sc),
        "duration": f"{sc.duration:g}",
        "description": sc.description,
        "gains": gain_controls(sc),
    }


def choices(default: str) -> dict[str, Any]:
    """The scenario, controller and trajectory names the page offers."""
    names = list(builtin_names())
    if default not in names:
        names.insert(0, default)
    return {
        "default": default,
        "scenarios": names,
        "controllers": list(control.NAMES),
        "trajectories": list(trajectories.NAMES),
    }
