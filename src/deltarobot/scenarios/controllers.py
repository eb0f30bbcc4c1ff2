"""Built-in controllers from a scenario's ``[controller]`` table: name and gain overrides."""

from __future__ import annotations

import dataclasses
from typing import Any

from .. import control
from ..control import CompiledController
from ..errors import ScenarioError


def _named(name: str) -> CompiledController:
    try:
        return control.get(name)
    except ValueError as exc:
        raise ScenarioError(f"controller.name: {exc}") from None


def gain_names(name: str) -> frozenset[str]:
    """The fields of the gain set of built-in controller ``name`` (the keys
    ``[controller.gains]`` may have).

    Raises
    ------
    ScenarioError
        Unknown controller.
    """
    return frozenset(f.name for f in dataclasses.fields(_named(name).gains))


def build_controller(name: str, gains: dict[str, Any] | None = None) -> CompiledController:
    """Built-in controller ``name`` with ``gains`` overriding fields of its gain set;
    ``epsilon`` is the switching function's parameter (its kind kept), as in the studies.

    Raises
    ------
    ScenarioError
        Unknown controller or gain name, or a gain value that is not allowed.
    """
    ctrl = _named(name)
    if not gains:
        return ctrl
    fields = {f.name for f in dataclasses.fields(ctrl.gains)}
    gains = dict(gains)
    if "epsilon" in gains and "switching" in fields:  # the switching parameter, kind kept
        try:
            gains["switching"] = control.Switching(ctrl.gains.switching.kind, gains.pop("epsilon"))
        except ValueError as exc:
            raise ScenarioError(f"controller.gains.epsilon for {name!r}: {exc}") from None
    unknown = set(gains) - fields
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
        return type(ctrl)(new_gains, **ctrl.options())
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
