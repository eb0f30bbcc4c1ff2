"""``study.json``: the definition of a study, written atomically and checked on resume.

Resuming checks the kind (``montecarlo``, ``sweep``, ``tune``, ``pareto``) and every key
of the definition but those a resume may change (e.g. ``n``); a damaged file is an
error that names it, and a fresh study never overwrites a study that has results or
the definition of another kind of study.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .atomic import atomic_write_text
from .errors import StudyError

RESULTS = "results.csv"
DEFINITION = "study.json"
FORMAT_VERSION = 1
_RESULT_FILES = (RESULTS, "evaluations.csv")  # the row files of the study kinds


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, allow_nan=True)


def read_definition(folder: Path) -> dict[str, Any] | None:
    """The record in ``folder/study.json`` (``None`` if there is none).

    Raises
    ------
    StudyError
        The file is not UTF-8 JSON holding an object with a ``kind`` and a
        ``definition`` (the message names the file).
    """
    path = Path(folder) / DEFINITION
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise StudyError(
            f"{path} is damaged ({exc}); it cannot be checked against this study — restore "
            "it, or start the study afresh in another --out folder"
        ) from None
    except OSError as exc:
        raise StudyError(f"cannot read {path}: {exc.strerror or exc}") from None
    if (
        not isinstance(record, dict)
        or not isinstance(record.get("kind"), str)
        or not isinstance(record.get("definition"), dict)
    ):
        raise StudyError(
            f"{path} is damaged (not a study definition: it lacks 'kind' or "
            "'definition'); restore it, or start the study afresh in another --out folder"
        )
    return record


def write_definition(
    folder: Path, kind: str, definition: Mapping[str, Any], *, resume: bool, ignore: Sequence[str]
) -> None:
    """Write ``study.json`` (atomically) or, on resume, check that it describes the same
    study.

    Keys in ``ignore`` (e.g. the number of runs, which a resume may raise) are not
    compared, and the file is updated to the new values.

    Raises
    ------
    StudyError
        On resume: no ``study.json``, a damaged one, or one that describes another
        study (another kind, or the first key of the definition that differs). Without
        resume: the folder already holds results.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / DEFINITION
    record = {"kind": kind, "format": FORMAT_VERSION, "definition": dict(definition)}
    if not resume:
        check_fresh(folder, kind)
    old = read_definition(folder) if resume else None
    if old is not None:
        if old["kind"] != kind:
            raise StudyError(
                f"--resume: {folder} holds a {old['kind']!r} study, not a {kind!r} one "
                f"(see {path}); resume it with `deltarobot {old['kind']} --resume`, or "
                "choose another --out folder"
            )
        old_def = old["definition"]
        new_def = json.loads(_canonical(record["definition"]))
        for key in sorted(set(old_def) | set(new_def)):
            if key in ignore:
                continue
            if _canonical(old_def.get(key)) != _canonical(new_def.get(key)):
                raise StudyError(
                    f"--resume: this is not the study in {folder}: its {key!r} differs "
                    f"({_short(old_def.get(key))} there, {_short(new_def.get(key))} now)"
                )
    elif resume and (folder / RESULTS).exists():
        raise StudyError(f"--resume: {path} is missing, so {folder} cannot be checked")
    text = json.dumps(record, indent=2, sort_keys=True, allow_nan=True) + "\n"
    if not path.exists() or path.read_bytes() != text.encode():
        atomic_write_text(path, text)


def check_fresh(folder: Path, kind: str | None = None) -> None:
    """A fresh study does not overwrite a study with results, nor a study of another
    ``kind`` (a damaged ``study.json`` without results is overwritten).

    Raises
    ------
    StudyError
        ``folder`` holds results, or the ``study.json`` of another kind of study.
    """
    folder = Path(folder)
    if kind is not None:
        try:
            old = read_definition(folder)
        except StudyError:
            old = None
        if old is not None and old["kind"] != kind:
            raise StudyError(
                f"{folder} holds a {old['kind']!r} study (see {folder / DEFINITION}), not a "
                f"{kind!r} one; choose another --out folder"
            )
    for name in _RESULT_FILES:
        results = folder / name
        if results.exists() and results.stat().st_size > 0:
            raise StudyError(
                f"{results} already holds results; pass --resume to complete that study "
                "or choose another --out folder"
            )


def _short(value: Any) -> str:
    text = _canonical(value)
    return text if len(text) <= 80 else text[:77] + "..."
