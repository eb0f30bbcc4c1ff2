"""Results on disk as they finish: an append-only CSV and the study's definition.

``results.csv`` has one row per run, keyed by its ``index``; each chunk is appended,
flushed and ``fsync``-ed, so an interrupted study (Ctrl-C, a killed process, a lost
machine) keeps every chunk that finished. On resume the file is read back; a last line
without its newline (the write that was cut) is dropped and the file truncated to the
last whole row, rows already present are skipped, and nothing is run twice.

``study.json`` holds the study's definition; resuming checks that it is the same study.
Floats are written with ``repr`` (shortest round-trip form), so the same study gives
the same file byte for byte, however it was chunked or interrupted.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .errors import StudyError

RESULTS = "results.csv"
DEFINITION = "study.json"
FORMAT_VERSION = 1


def _cell(value: Any) -> str:
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, float):  # repr: the shortest text that reads back; inf, -inf, nan
        return repr(float(value))
    if value is None:
        return ""
    return str(value)


def parse_cell(text: str) -> Any:
    """A CSV cell back as int, float or str (``nan`` and ``inf`` are floats)."""
    if text == "":
        return ""
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


class ResultStore:
    """The results CSV of one study: read back what exists, append chunks durably.

    Parameters
    ----------
    path : Path
        The CSV file.
    columns : sequence of str
        Its columns; the first is ``index``.
    resume : bool
        Keep existing rows (dropping a cut last line); otherwise an existing file with
        rows is an error, so that nothing saved is overwritten.

    Raises
    ------
    StudyError
        The file has rows and ``resume`` is false, or its header differs from ``columns``,
        or a row in the middle is malformed.
    """

    def __init__(self, path: Path, columns: Sequence[str], *, resume: bool) -> None:
        if not columns or columns[0] != "index":
            raise StudyError("the first results column must be 'index'")
        self.path = Path(path)
        self.columns = list(columns)
        self.rows: dict[int, dict[str, Any]] = {}
        self.dropped_partial = False
        if self.path.exists() and self.path.stat().st_size > 0:
            if not resume:
                raise StudyError(
                    f"{self.path} already holds results; pass --resume to complete that study "
                    "or choose another --out folder"
                )
            self._load()
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with open(self.path, "w", newline="") as f:
                f.write(self._line(self.columns))
                f.flush()
                os.fsync(f.fileno())

    def _line(self, cells: Iterable[Any]) -> str:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([_cell(c) for c in cells])
        return buf.getvalue()

    def _load(self) -> None:
        data = self.path.read_bytes()
        good = data.rfind(b"\n") + 1  # bytes up to the last whole line
        if good < len(data):
            self.dropped_partial = True
        text = data[:good].decode("utf-8", errors="strict")
        lines = text.split("\n")[:-1]
        if not lines:
            raise StudyError(f"{self.path} has no header line; remove it or choose another --out")
        header = next(csv.reader([lines[0]]))
        if header != self.columns:
            raise StudyError(
                f"{self.path} has columns {header[:6]}... that differ from this study's "
                f"{self.columns[:6]}...; it is a different study (choose another --out)"
            )
        keep = len(lines[0].encode()) + 1
        for n, line in enumerate(lines[1:], start=2):
            cells = next(csv.reader([line]))
            if len(cells) != len(self.columns):
                if n == len(lines):  # a cut last line that happens to end at a newline
                    self.dropped_partial = True
                    break
                raise StudyError(
                    f"{self.path} line {n} has {len(cells)} cells, expected "
                    f"{len(self.columns)}; the file is damaged"
                )
            row = {c: parse_cell(v) for c, v in zip(self.columns, cells, strict=True)}
            index = int(row["index"])
            if index not in self.rows:
                self.rows[index] = row
            keep += len(line.encode()) + 1
        if self.dropped_partial:
            with open(self.path, "r+b") as f:
                f.truncate(keep)
                f.flush()
                os.fsync(f.fileno())

    @property
    def done(self) -> set[int]:
        """Indices of the runs already in the file."""
        return set(self.rows)

    def append(self, rows: Sequence[Mapping[str, Any]]) -> None:
        """Append ``rows`` (each with every column), then flush and fsync.

        Raises
        ------
        StudyError
            A row lacks a column, or its index is already in the file.
        """
        text = []
        for row in rows:
            missing = [c for c in self.columns if c not in row]
            if missing:
                raise StudyError(f"result row lacks column(s) {missing}")
            index = int(row["index"])
            if index in self.rows:
                raise StudyError(f"run {index} is already in {self.path}")
            text.append(self._line(row[c] for c in self.columns))
        with open(self.path, "a", newline="") as f:
            f.write("".join(text))
            f.flush()
            os.fsync(f.fileno())
        for row in rows:
            self.rows[int(row["index"])] = {c: parse_cell(_cell(row[c])) for c in self.columns}

    def sorted_rows(self) -> list[dict[str, Any]]:
        """Every row, by index."""
        return [self.rows[i] for i in sorted(self.rows)]


def write_table(rows: Sequence[Mapping[str, Any]], path: Path, empty_header: str) -> Path:
    """A summary table as CSV: the first row's keys as the header (``empty_header``
    alone if there are no rows), floats written with ``repr`` so they read back exactly."""
    keys = list(rows[0]) if rows else [empty_header]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        for row in rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
    return path


def read_results(path: Path) -> list[dict[str, Any]]:
    """The rows of a results CSV (a cut last line ignored), by index."""
    with open(path, newline="") as f:
        text = f.read()
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    rows = [
        {c: parse_cell(v) for c, v in zip(header, cells, strict=True)}
        for cells in reader
        if len(cells) == len(header)
    ]
    return sorted(rows, key=lambda r: int(r["index"]))


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, allow_nan=True)


def write_definition(
    folder: Path, kind: str, definition: Mapping[str, Any], *, resume: bool, ignore: Sequence[str]
) -> None:
    """Write ``study.json`` or, on resume, check that it describes the same study.

    Keys in ``ignore`` (e.g. the number of runs, which a resume may raise) are not
    compared, and the file is updated to the new values.

    Raises
    ------
    StudyError
        On resume: no ``study.json``, or one that describes another study (the message
        names the first key that differs).
    """
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / DEFINITION
    record = {"kind": kind, "format": FORMAT_VERSION, "definition": dict(definition)}
    if resume and path.exists():
        old = json.loads(path.read_text())
        if old.get("kind") != kind:
            raise StudyError(f"{path} is a {old.get('kind')!r} study, not {kind!r}")
        old_def = old.get("definition", {})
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
    path.write_text(json.dumps(record, indent=2, sort_keys=True, allow_nan=True) + "\n")


def _short(value: Any) -> str:
    text = _canonical(value)
    return text if len(text) <= 80 else text[:77] + "..."
