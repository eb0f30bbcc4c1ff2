"""The ``deltarobot`` command line: it parses arguments and calls the Python API.

Each ``cmd_*.py`` module in this package adds its sub-commands through a
``register(subparsers)`` function; they are discovered, so a new command is a new
module and nothing else.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import warnings
from collections.abc import Callable, Sequence
from typing import TextIO

from .. import __version__
from ..errors import DeltaRobotError, ResultWarning


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every discovered sub-command."""
    parser = argparse.ArgumentParser(
        prog="deltarobot",
        description=(
            "Model, simulate and control 3-DOF Delta robots. Without a command, "
            "`deltarobot run` reproduces the thesis experiment (ANFTSMC tracking a circle)."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"deltarobot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("cmd_"):
            module = importlib.import_module(f"{__name__}.{info.name}")
            module.register(sub)
    return parser


def _warning_printer(command: str) -> Callable[..., None]:
    """A ``warnings.showwarning`` that prints a :class:`ResultWarning` as one line,
    ``deltarobot COMMAND: warning: ...``, and other warnings as usual."""

    def show(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        if issubclass(category, ResultWarning):
            print(f"deltarobot {command}: warning: {message}", file=sys.stderr)
        else:
            (file or sys.stderr).write(
                warnings.formatwarning(message, category, filename, lineno, line)
            )

    return show


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit status."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or (argv[0].startswith("-") and argv[0] not in ("-h", "--help", "--version")):
        argv = ["run", *argv]  # the main job is the default command
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warning_printer(args.command)
            return int(args.func(args) or 0)
    except DeltaRobotError as exc:
        print(f"deltarobot {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print(f"deltarobot {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
