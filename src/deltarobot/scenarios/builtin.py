"""The scenario files shipped with the package, and reading a scenario by name or path."""

from __future__ import annotations

import os
import stat
from importlib import resources
from pathlib import Path

from ..errors import ScenarioError


def builtin_names() -> tuple[str, ...]:
    """Names of the scenarios shipped with the package."""
    files = resources.files(__package__).joinpath("builtin")
    return tuple(sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".toml")))


#: the largest scenario file read [bytes]; the shipped ones are about 1 KiB
MAX_SCENARIO_BYTES = 1 << 20


def read_scenario_text(name_or_path: str | Path) -> tuple[str, str]:
    """The TOML text of a built-in scenario or a file, and a label of where it came from.

    A file must be a regular file (not a device such as ``/dev/zero``, a pipe or a
    folder) of at most :data:`MAX_SCENARIO_BYTES`, checked before it is read, in UTF-8.

    Raises
    ------
    ScenarioError
        Unknown name, or a file that cannot be read, is not a regular file, is too large
        or is not UTF-8 text; the message names the file.
    """
    key = str(name_or_path)
    if key in builtin_names():
        path = resources.files(__package__).joinpath("builtin", f"{key}.toml")
        return path.read_text(encoding="utf-8"), f"built-in scenario {key!r}"
    path = Path(key)
    if path.suffix == ".toml" or os.path.lexists(path):
        return _decode(_read_capped(path), path), str(path)
    raise ScenarioError(
        f"no scenario {key!r}: not a file and not a built-in ({', '.join(builtin_names())})"
    )


def _read_capped(path: Path) -> bytes:
    """The bytes of the regular file ``path``, refused before reading when too large."""
    try:
        # O_NONBLOCK: a pipe put there is not waited on (it is refused below)
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario file {path}: {exc.strerror}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ScenarioError(
                f"scenario file {path} is not a regular file ({_kind(st.st_mode)}); give a "
                "TOML file"
            )
        if st.st_size > MAX_SCENARIO_BYTES:
            raise ScenarioError(
                f"scenario file {path} is {st.st_size} bytes, more than the "
                f"{MAX_SCENARIO_BYTES} a scenario file may have"
            )
        chunks = []
        size = 0
        while size <= MAX_SCENARIO_BYTES and (chunk := os.read(fd, 1 << 16)):
            chunks.append(chunk)
            size += len(chunk)
        data = b"".join(chunks)
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario file {path}: {exc.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > MAX_SCENARIO_BYTES:  # grew after the check
        raise ScenarioError(
            f"scenario file {path} is more than the {MAX_SCENARIO_BYTES} bytes a scenario "
            "file may have"
        )
    return data


def _kind(mode: int) -> str:
    for test, what in (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a pipe"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return what
    return "not a regular file"


def _decode(data: bytes, path: Path) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ScenarioError(
            f"scenario file {path} is not UTF-8 text: byte 0x{data[exc.start]:02x} at "
            f"offset {exc.start} (line {line}) cannot be decoded"
        ) from None
