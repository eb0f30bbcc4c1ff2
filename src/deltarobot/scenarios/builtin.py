"""The scenario files shipped with the package, and reading a scenario by name or path."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from ..errors import ScenarioError


def builtin_names() -> tuple[str, ...]:
    """Names of the scenarios shipped with the package."""
    files = resources.files(__package__).joinpath("builtin")
    return tuple(sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".toml")))


def read_scenario_text(name_or_path: str | Path) -> tuple[str, str]:
    """The TOML text of a built-in scenario or a file, and a label of where it came from.

    Raises
    ------
    ScenarioError
        Unknown name, or a file that cannot be read.
    """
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
