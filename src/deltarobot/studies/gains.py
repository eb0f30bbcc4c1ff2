"""Gains as study variables: which keys a sweep or a tuner may set, and setting them.

A key is a field of the controller's gains dataclass that holds a number (a per-joint
gain such as CSMC's ``k_s`` is set to the same value on the three joints), or one of
two shorthands:

* ``epsilon``: the parameter of the switching function (``tanh`` ε, saturation Φ,
  ``arctan`` slope c), the kind kept;
* ``lambda``: the three ANFTSMC adaptation rates λ0 = λ1 = λ2.

New gains come from :func:`dataclasses.replace` on the gains dataclass, so its
validation applies; the kernel's vector is then ``gains.vector()``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .. import control
from ..control import CompiledController, Switching
from ..scenarios import Scenario
from .errors import StudyError

SHORTHANDS = ("epsilon", "lambda")


#: keys tuned when none are given, by controller class
DEFAULT_KEYS = {
    "CSMC": ("lam", "k_pd", "k_s"),
    "RNFTSMC": ("k", "eta", "epsilon"),
    "ANFTSMC": ("k", "eta", "epsilon"),
    "PDGravity": ("kp", "kd"),
    "ComputedTorque": ("kp", "kd"),
    "DOBCSMC": ("lam", "k_pd", "observer_bandwidth"),
    "DOBANFTSMC": ("k", "eta", "observer_bandwidth"),
    "TDENFTSMC": ("k", "m_bar", "filter_hz"),
    "SuperTwisting": ("lam", "k1", "k2"),
    "TVNFTSMC": ("k", "eta", "epsilon"),
}


def base_controller(scenario: Scenario, name: str | None = None) -> tuple[str, CompiledController]:
    """The controller a study varies: ``name``'s named gain set, or the scenario's own.

    Raises
    ------
    StudyError
        ``name`` is not a built-in controller, or the scenario's controller is not one.
    """
    if name is None:
        ctrl = scenario.controller
        if not isinstance(ctrl, CompiledController):
            raise StudyError(
                f"scenario {scenario.name!r} has a Python controller; studies need a built-in "
                f"one ({', '.join(control.NAMES)})"
            )
        return scenario.controller_name, ctrl
    try:
        return name, control.get(name)
    except ValueError as exc:
        raise StudyError(f"--controller: {exc}") from None


def gain_keys(ctrl: CompiledController) -> tuple[str, ...]:
    """The keys :func:`with_gains` accepts for ``ctrl``."""
    keys = []
    for f in dataclasses.fields(ctrl.gains):
        value = getattr(ctrl.gains, f.name)
        if isinstance(value, bool):
            continue
        if isinstance(value, int | float) or (
            isinstance(value, tuple) and f.name != "b_hat0" and len(value) == 3
        ):
            keys.append(f.name)
    if hasattr(ctrl.gains, "switching"):
        keys.append("epsilon")
    if hasattr(ctrl.gains, "lambda0"):
        keys.append("lambda")
    return tuple(keys)


def check_keys(ctrl: CompiledController, name: str, keys: Any) -> None:
    """Raise a :class:`StudyError` naming the allowed keys if one of ``keys`` is not one."""
    allowed = gain_keys(ctrl)
    bad = [k for k in keys if k not in allowed]
    if bad:
        raise StudyError(
            f"unknown gain key(s) {bad} for controller {name!r}; allowed: {', '.join(allowed)}"
        )


def gain_value(ctrl: CompiledController, key: str) -> float:
    """The current value of ``key`` (a per-joint gain: the geometric mean of its three).

    Raises
    ------
    StudyError
        ``key`` is not one of :func:`gain_keys`.
    """
    check_keys(ctrl, type(ctrl).__name__, [key])
    g = ctrl.gains
    if key == "epsilon":
        return float(g.switching.parameter)
    if key == "lambda":
        return float(np.mean([g.lambda0, g.lambda1, g.lambda2]))
    value = getattr(g, key)
    if isinstance(value, tuple):
        arr = np.asarray(value, dtype=float)
        return float(np.exp(np.mean(np.log(arr)))) if np.all(arr > 0) else float(arr.mean())
    return float(value)


def with_gains(ctrl: CompiledController, values: Mapping[str, float]) -> CompiledController:
    """A controller of the same class and options with the gains ``values`` set.

    Raises
    ------
    StudyError
        A key is not one of :func:`gain_keys`.
    ValueError
        A value the gains dataclass rejects (its message names the gain and the range).
    """
    check_keys(ctrl, type(ctrl).__name__, values)
    g = ctrl.gains
    changes: dict[str, Any] = {}
    for key, raw in values.items():
        v = float(raw)
        if not math.isfinite(v):
            raise ValueError(f"gain {key} must be finite, got {raw!r}")
        if key == "epsilon":
            changes["switching"] = Switching(g.switching.kind, v)
        elif key == "lambda":
            changes.update(lambda0=v, lambda1=v, lambda2=v)
        elif isinstance(getattr(g, key), tuple):
            changes[key] = (v, v, v)
        else:
            changes[key] = v
    return type(ctrl)(dataclasses.replace(g, **changes), **ctrl.options())


def scenario_with_gains(
    scenario: Scenario, name: str, ctrl: CompiledController, values: Mapping[str, float]
) -> Scenario:
    """``scenario`` running ``ctrl`` (named ``name``) with the gains ``values`` set.

    Raises
    ------
    StudyError, ValueError
        As :func:`with_gains`.
    """
    return dataclasses.replace(scenario, controller=with_gains(ctrl, values), controller_name=name)
