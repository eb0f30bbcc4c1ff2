"""The options of every command that runs a scenario, and the scenario they describe.

``SCENARIO`` (a built-in name or a TOML file), ``--trajectory``, ``--plant``,
``--duration`` and ``--set KEY=VALUE`` (repeatable) act on the file's TOML dictionary
before it is validated (:mod:`deltarobot.scenarios.overrides`), so a bad value is
reported as it would be from a file; ``--controller`` (where a command has it) too.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from .. import trajectories
from ..metrics import T_STEADY
from ..scenarios import PlantKind, Scenario, load_with_overrides
from ..scenarios.overrides import EXAMPLE
from ._args import add_list_option, steady_duration


def add_set_option(p: argparse.ArgumentParser, what: str = "the scenario") -> None:
    """``--set KEY=VALUE``, repeatable."""
    add_list_option(
        p,
        "--set",
        "KEY=VALUE",
        dest="overrides",
        help=f"change a key of {what}'s TOML, {EXAMPLE}; VALUE is a TOML value "
        "(a bare word is a string); repeat for several (see docs/scenarios.md)",
    )


def add_scenario_options(p: argparse.ArgumentParser) -> None:
    """The options shared by every command that runs a scenario."""
    p.add_argument(
        "scenario",
        nargs="?",
        default="thesis-circle",
        help="built-in scenario name or path to a TOML file (default: thesis-circle)",
    )
    p.add_argument("--trajectory", choices=trajectories.NAMES, help="replace the trajectory")
    p.add_argument("--plant", choices=[k.value for k in PlantKind], help="replace the plant model")
    p.add_argument(
        "--duration",
        type=steady_duration,
        metavar="S",
        help=f"simulated time [s], at least {T_STEADY:g} (the metrics' window starts there)",
    )
    add_set_option(p)


def note(args: argparse.Namespace, text: str) -> None:
    """A one-line note on stderr, ``deltarobot COMMAND: note: ...``."""
    print(f"deltarobot {args.command}: note: {text}", file=sys.stderr)


def scenario_from_args(args: argparse.Namespace, controller: str | None = None) -> Scenario:
    """The scenario named on the command line with its changes applied, in this order:
    ``controller`` (keeping the file's gains where they are the new controller's),
    ``--trajectory``, ``--plant``, ``--duration``, then each ``--set``.

    Raises
    ------
    ScenarioError
        As for a file, naming the key, the value and what is allowed.
    """
    values = {}
    given = []
    for key, path in (
        ("trajectory", "trajectory"),
        ("plant", "plant.model"),
        ("duration", "simulation.duration"),
    ):
        value = getattr(args, key, None)
        if value is not None:
            values[path] = {"name": value} if key == "trajectory" else value
            given.append(f"--{key} {value}")
    items = list(getattr(args, "overrides", None) or [])
    given += [f"--set {item}" for item in items]
    sc, replaced = load_with_overrides(
        args.scenario,
        controller=controller,
        values=values,
        items=items,
        changed=f"[changed on the command line: {', '.join(given)}]" if given else "",
    )
    if replaced:
        note(args, replaced)
    return sc


#: the longest slug :func:`safe_slug` returns
SLUG_LENGTH = 64


def safe_slug(text: str, limit: int = SLUG_LENGTH) -> str:
    """``text`` as one harmless file-name component (docs/guarantees.md).

    Only ASCII letters, digits, ``-``, ``_`` and ``.`` are kept: every run of other
    characters (``/``, ``\\``, spaces, NUL, non-ASCII) and every ``..`` becomes one ``-``;
    no leading or trailing ``.`` or ``-``; at most ``limit`` characters; ``"unnamed"``
    when nothing is left. ``"x/../../../ESCAPED"`` becomes ``"x-ESCAPED"``.
    """
    slug = re.sub(r"[^A-Za-z0-9_.-]+", "-", str(text))
    slug = re.sub(r"\.{2,}", "-", slug)
    slug = re.sub(r"-{2,}", "-", slug).strip(".-")[:limit].rstrip(".-")
    return slug or "unnamed"


def default_out(name: str, tag: str) -> Path:
    """A fresh run folder under ``runs/``: ``runs/<stamp>-<name>-<tag>``, ``name`` (the
    scenario's) and the tag reduced to :func:`safe_slug`, so the folder stays under ``runs/``."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    base = Path("runs") / f"{stamp}-{safe_slug(name)}-{safe_slug(tag)}"
    path, n = base, 1
    while path.exists():
        n += 1
        path = base.with_name(f"{base.name}-{n}")
    return path
