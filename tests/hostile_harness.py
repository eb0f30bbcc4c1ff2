"""The machinery of the hostile-input audit (tests/test_hostile_inputs.py).

A case is one bad input or fault, against the command line (``deltarobot.cli.main``
in-process) or the Python API, with what its error must name. :func:`replay` runs it and
classifies the result:

* **good**: a clean error. On the command line, exit status 2 and a last line of stderr
  ``deltarobot CMD: error: ...`` that names what was wrong, no traceback; in the API, one
  of the package's errors, a ``ValueError`` or a ``TypeError`` (not a bare ``KeyError``,
  ``IndexError`` or ``AttributeError``) whose message names the bad key or value;
* **weak**: an error, but with a traceback, another exit status, another exception class
  or a message that does not name what was wrong;
* **bad**: no error where there must be one (exit status 0, a return), or a file left
  under a name the case forbids (a half-written output, an escaped path, a file created
  by an injection attempt).

A few cases (:func:`works`) are hostile inputs that must be *accepted* harmlessly (a
scenario name that tries to escape ``runs/``, a damaged row on ``--resume``): good when
the command succeeds and the case's check finds nothing wrong, bad when it finds
something, weak when the command fails.
"""

from __future__ import annotations

import os
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from deltarobot.cli import main
from deltarobot.errors import DeltaRobotError

Setup = Callable[[Path], Any]


@dataclass(frozen=True)
class Case:
    """One hostile input: ``argv`` for the command line (``{tmp}`` is the case's own
    folder) or ``call(tmp)`` for the API; ``names`` are the words (any case) the error
    must contain; ``forbid`` paths under ``{tmp}`` that must not exist afterwards."""

    name: str
    names: tuple[str, ...]
    argv: tuple[str, ...] = ()
    call: Callable[[Path], Any] | None = None
    setup: Setup | None = None
    forbid: tuple[str, ...] = ()
    succeeds: bool = False
    check: Callable[[Path], str | None] | None = None

    @property
    def kind(self) -> str:
        return "api" if self.call is not None else "cli"


def cli(
    name: str,
    argv: Sequence[str],
    *names: str,
    setup: Setup | None = None,
    forbid: Sequence[str] = (),
) -> Case:
    """A command-line case: ``deltarobot *argv`` must fail cleanly, naming ``names``."""
    return Case(name, tuple(names), argv=tuple(argv), setup=setup, forbid=tuple(forbid))


def works(
    name: str,
    argv: Sequence[str],
    check: Callable[[Path], str | None],
    *,
    setup: Setup | None = None,
) -> Case:
    """A command-line case that must succeed harmlessly: exit status 0, and
    ``check(tmp)`` (what went wrong, or None) finds nothing wrong."""
    return Case(name, (), argv=tuple(argv), setup=setup, succeeds=True, check=check)


def api(
    name: str,
    call: Callable[[Path], Any],
    *names: str,
    setup: Setup | None = None,
    forbid: Sequence[str] = (),
) -> Case:
    """An API case: ``call(tmp)`` must raise a clean error naming ``names``."""
    return Case(name, tuple(names), call=call, setup=setup, forbid=tuple(forbid))


@dataclass
class Verdict:
    case: Case
    grade: str  # good | weak | bad
    why: str


def _named(text: str, names: Sequence[str]) -> list[str]:
    low = text.lower()
    return [n for n in names if n.lower() not in low]


def _forbidden(case: Case, tmp: Path) -> list[str]:
    return [p for p in case.forbid if (tmp / p).exists()]


def _replay_cli(case: Case, tmp: Path, capsys: pytest.CaptureFixture[str]) -> Verdict:
    argv = [a.replace("{tmp}", str(tmp)) for a in case.argv]
    command = argv[0]
    capsys.readouterr()
    try:
        rc: Any = main(argv)
    except SystemExit as exc:
        rc = exc.code
    except BaseException as exc:  # a traceback reaches the user
        capsys.readouterr()
        if isinstance(exc, KeyboardInterrupt):
            raise
        return Verdict(case, "weak", f"traceback: {type(exc).__name__}: {exc}"[:200])
    out, err = capsys.readouterr()
    lines = [line for line in err.splitlines() if line.strip()]
    last = lines[-1] if lines else ""
    if case.succeeds:
        if rc != 0:
            return Verdict(case, "weak", f"exit {rc} where it should work: {last[:160]!r}")
        problem = case.check(tmp) if case.check is not None else None
        return Verdict(case, "bad" if problem else "good", problem or "ran harmlessly")
    if rc == 0:
        return Verdict(case, "bad", f"exit status 0; stdout {out[-120:]!r}")
    if "Traceback" in err:
        return Verdict(case, "weak", f"exit {rc} with a traceback: {last[:160]}")
    # argparse's own parser reports an unknown command or option as `deltarobot: error:`
    if rc != 2 or not last.startswith((f"deltarobot {command}: error: ", "deltarobot: error: ")):
        return Verdict(case, "weak", f"exit {rc}, last line {last[:160]!r}")
    missing = _named(last, case.names)
    if missing:
        return Verdict(case, "weak", f"does not name {missing}: {last[:200]}")
    return Verdict(case, "good", last[:200])


def _replay_api(case: Case, tmp: Path) -> Verdict:
    assert case.call is not None
    try:
        value = case.call(tmp)
    except (DeltaRobotError, ValueError, TypeError) as exc:
        if isinstance(exc, (KeyError, IndexError, AttributeError)):
            return Verdict(case, "weak", f"bare {type(exc).__name__}: {exc}"[:200])
        text = f"{type(exc).__name__}: {exc}"
        missing = _named(str(exc), case.names)
        if missing:
            return Verdict(case, "weak", f"does not name {missing}: {text[:200]}")
        return Verdict(case, "good", text[:200])
    except MemoryError as exc:  # not the package's ResourceError: an allocation failed
        return Verdict(case, "bad", f"MemoryError: {exc}"[:200])
    except Exception as exc:
        where = traceback.extract_tb(exc.__traceback__)[-1]
        return Verdict(
            case, "weak", f"{type(exc).__name__}: {exc} (at {where.name}:{where.lineno})"[:200]
        )
    return Verdict(case, "bad", f"no error; returned {value!r}"[:200])


def replay(case: Case, tmp: Path, capsys: pytest.CaptureFixture[str]) -> Verdict:
    """Run ``case`` in the empty folder ``tmp`` and grade it."""
    tmp.mkdir(parents=True, exist_ok=True)
    cleanup = case.setup(tmp) if case.setup is not None else None
    here = Path.cwd()
    os.chdir(tmp)  # a default `runs/` folder lands in the case's own folder
    try:
        verdict = _replay_cli(case, tmp, capsys) if case.kind == "cli" else _replay_api(case, tmp)
    finally:
        os.chdir(here)
        if callable(cleanup):
            cleanup()
    if left := _forbidden(case, tmp):
        verdict = Verdict(case, "bad", f"left {left} ({verdict.why})"[:200])
    return verdict


def summary(verdicts: Sequence[Verdict]) -> str:
    """The counts per kind and grade, then every case that is not good."""
    lines = ["", "hostile inputs: kind  cases  good  weak  bad"]
    for kind in ("cli", "api"):
        vs = [v for v in verdicts if v.case.kind == kind]
        n = {g: sum(v.grade == g for v in vs) for g in ("good", "weak", "bad")}
        lines.append(
            f"                {kind}   {len(vs):5}  {n['good']:4}  {n['weak']:4}  {n['bad']:3}"
        )
    n = {g: sum(v.grade == g for v in verdicts) for g in ("good", "weak", "bad")}
    lines.append(
        f"                all   {len(verdicts):5}  {n['good']:4}  {n['weak']:4}  {n['bad']:3}"
    )
    for v in verdicts:
        if v.grade != "good":
            lines.append(f"  {v.grade:4} {v.case.kind} {v.case.name}: {v.why}")
    return "\n".join(lines)
