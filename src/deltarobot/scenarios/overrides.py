"""Changes to a scenario's TOML dictionary before it is validated: ``--set KEY=VALUE``
and ``--controller NAME`` of the command line.

Both act on the dictionary of the file (not on the :class:`Scenario`), so that a bad
value is reported by :func:`~deltarobot.scenarios.scenario_from_dict` exactly as it would
be from a file: naming the key, the value and what is allowed.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import ScenarioError
from .controllers import gain_names
from .parse import TOP_LEVEL_KEYS, read_scenario_dict, scenario_from_dict
from .scenario import Scenario

EXAMPLE = "e.g. controller.gains.k=400, simulation.duration=4 or trajectory.name=figure8"


def parse_value(text: str) -> Any:
    """``text`` read as a TOML value (``400``, ``1e-3``, ``inf``, ``true``, ``[0.01, 0, 0]``,
    ``"x"``), or the bare string itself where it is none (``figure8``).

    Raises
    ------
    ScenarioError
        Arrays or tables nested too deeply for the TOML reader.
    """
    try:
        parsed = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:
        raise ScenarioError(
            f"--set value {text[:40]!r}...: arrays and tables nest too deeply to read"
        ) from None
    return parsed["v"] if set(parsed) == {"v"} else text


def parse_item(item: str) -> tuple[tuple[str, ...], Any]:
    """``"a.b.c=VALUE"`` as the key path ``("a", "b", "c")`` and the parsed value.

    Raises
    ------
    ScenarioError
        No ``=``, an empty key or an empty part of the path, or an unknown top-level key.
    """
    key, sep, text = item.partition("=")
    path = tuple(part.strip() for part in key.split("."))
    if not sep or not all(path):
        raise ScenarioError(f"--set {item!r}: expected KEY=VALUE with a dotted KEY, {EXAMPLE}")
    if path[0] not in TOP_LEVEL_KEYS:
        raise ScenarioError(
            f"--set {item!r}: unknown top-level key {path[0]!r}; "
            f"allowed: {', '.join(sorted(TOP_LEVEL_KEYS))}"
        )
    return path, parse_value(text.strip())


def set_key(data: dict[str, Any], path: tuple[str, ...], value: Any, item: str = "") -> None:
    """Set ``data[path[0]][path[1]]... = value`` in place, creating missing tables.

    Raises
    ------
    ScenarioError
        A part of the path other than the last is a value, not a table.
    """
    node = data
    for depth, part in enumerate(path[:-1]):
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            where = ".".join(path[: depth + 1])
            raise ScenarioError(
                f"--set {item or '.'.join(path)!r}: {where} is a value ({child!r}), not a table"
            )
        node = child
    node[path[-1]] = value


def apply_overrides(data: dict[str, Any], items: Iterable[str]) -> dict[str, Any]:
    """A copy of the scenario dictionary ``data`` with each ``KEY=VALUE`` of ``items`` set.

    KEY is a dotted path into the TOML tables (``controller.gains.k``); VALUE is read
    as a TOML value, else taken as a bare string. Later items win. The result is not
    validated: pass it to :func:`~deltarobot.scenarios.scenario_from_dict`.

    Raises
    ------
    ScenarioError
        A malformed item or an unknown top-level key.
    """
    out = copy.deepcopy(data)
    for item in items:
        path, value = parse_item(item)
        set_key(out, path, value, item)
    return out


def switch_controller(data: dict[str, Any], name: str) -> tuple[dict[str, Any], str | None]:
    """A copy of ``data`` running the built-in controller ``name``, and a note or None.

    The file's ``[controller.gains]`` are kept when every key is a gain of ``name``;
    otherwise they are dropped and the note says so.

    Raises
    ------
    ScenarioError
        Unknown controller.
    """
    allowed = gain_names(name)
    out = copy.deepcopy(data)
    ctrl = out.get("controller")
    if not isinstance(ctrl, dict):
        ctrl = out["controller"] = {}
    ctrl["name"] = name
    gains = ctrl.get("gains")
    if not isinstance(gains, dict) or not gains or set(gains) <= allowed:
        return out, None
    del ctrl["gains"]
    foreign = ", ".join(sorted(set(gains) - allowed))
    return out, (
        f"--controller {name} replaces the file's [controller.gains] "
        f"({', '.join(gains)}) with its own: {foreign} not gain(s) of {name}"
    )


def load_with_overrides(
    name_or_path: str | Path,
    *,
    controller: str | None = None,
    values: Mapping[str, Any] | None = None,
    items: Sequence[str] = (),
    changed: str = "",
) -> tuple[Scenario, str | None]:
    """A scenario file with changes applied to its dictionary before validation, in this
    order: ``controller`` (:func:`switch_controller`), ``values`` (dotted key → value,
    already typed), then ``items`` (``KEY=VALUE`` texts, :func:`apply_overrides`).
    ``changed``, when given, is appended to the description. Returns the scenario and
    :func:`switch_controller`'s note (None when the file's gains are kept or there are none).

    Raises
    ------
    ScenarioError
        As :func:`~deltarobot.scenarios.load_scenario`, the source named with the
        ``--set`` items.
    """
    data, source = read_scenario_dict(name_or_path)
    note = None
    if controller:
        data, note = switch_controller(data, controller)
    for key, value in (values or {}).items():  # the short forms: --duration, --plant, ...
        try:
            set_key(data, tuple(key.split(".")), value)
        except ScenarioError:  # the file's table is a value: report it as the file's error
            scenario_from_dict(data, source)
            raise
    if items:
        data = apply_overrides(data, items)
        # a byte that is not UTF-8 (a lone surrogate in argv) shown as \udcff, printable
        shown = (item.encode("utf-8", "backslashreplace").decode() for item in items)
        source = f"{source} with {', '.join(f'--set {item}' for item in shown)}"
    if changed and isinstance(data.get("description", ""), str):  # else refused below
        data["description"] = f"{data.get('description', '')} {changed}"
    return scenario_from_dict(data, source), note
