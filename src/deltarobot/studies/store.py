"""Results on disk as they finish: an append-only CSV and the study's definition.

``results.csv`` has one row per run, keyed by its ``index``; each chunk is appended,
flushed and ``fsync``-ed, so an interrupted study (Ctrl-C, a killed process, a lost
machine) keeps every chunk that finished. On resume the file is read back and checked:

* a last line without its newline (the write that was cut) is dropped;
* a row repeated exactly (the same index, the same cells) is kept once;
* a damaged row (a short or long row, an index that is not a whole number >= 0, a
  value that does not read as its column's type, e.g. a non-finite seed or a text
  where a number is required) and every version of an index whose rows conflict are
  set aside, appended to ``results.rejected.csv`` (line number, reason, the raw line),
  and those runs are run again.

When anything was repaired the file is rewritten (atomically) with the rows kept, and
:attr:`ResultStore.repairs` says what was done in one line. Rows already present are
skipped, and nothing is run twice.

``study.json`` holds the study's definition; resuming checks that it is the same study
(the same kind, the same definition; a damaged file is an error naming it). Floats are
written with ``repr`` (shortest round-trip form), so the same study gives the same file
byte for byte, however it was chunked or interrupted.

Every whole file a study writes (``study.json``, the summaries, reports, scenarios,
figures, the header of a fresh ``results.csv``) is written to a temporary name in the
same folder, fsync-ed and renamed (:func:`atomic_write_text`, :func:`atomic_output`),
so it is either whole or absent.
"""

from __future__ import annotations

import csv
import io
import math
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .atomic import atomic_figure, atomic_output, atomic_write_text, fsync_dir, umask
from .definition import (
    DEFINITION,
    FORMAT_VERSION,
    RESULTS,
    check_fresh,
    read_definition,
    write_definition,
)
from .errors import StudyError

__all__ = [
    "DEFINITION",
    "FINITE",
    "FORMAT_VERSION",
    "INT",
    "NUMBER",
    "RESULTS",
    "TEXT",
    "ResultStore",
    "atomic_figure",
    "atomic_output",
    "atomic_write_text",
    "check_fresh",
    "parse_cell",
    "read_definition",
    "read_results",
    "write_definition",
    "write_table",
]


#: column kinds a :class:`ResultStore` checks on resume
INT, FINITE, NUMBER, TEXT = "int", "finite", "number", "text"


# --- cells ------------------------------------------------------------------------------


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


def _bad_cell(kind: str, value: Any) -> str | None:
    """Why ``value`` (parsed) is not of ``kind``, or None."""
    number = isinstance(value, int | float) and not isinstance(value, bool)
    if kind == INT:
        return None if isinstance(value, int) else "not a whole number"
    if kind == FINITE:
        return None if number and math.isfinite(value) else "not a finite number"
    if kind == NUMBER:
        return None if number else "not a number"
    return None


class ResultStore:
    """The results CSV of one study: read back what exists, append chunks durably.

    Parameters
    ----------
    path : Path
        The CSV file.
    columns : sequence of str
        Its columns; the first is ``index``.
    resume : bool
        Keep existing rows (dropping a cut last line, repairing duplicates and damaged
        rows, see the module docstring); otherwise an existing file with rows is an
        error, so that nothing saved is overwritten.
    kinds : mapping, optional
        Column name to :data:`INT`, :data:`FINITE`, :data:`NUMBER` or :data:`TEXT`,
        checked on resume; ``index`` is always a whole number >= 0.
    allowed : mapping, optional
        Column name to the values it may hold (e.g. ``status``), checked on resume.

    Raises
    ------
    StudyError
        The file has rows and ``resume`` is false, or its header differs from
        ``columns``, or it is not UTF-8 text.
    """

    def __init__(
        self,
        path: Path,
        columns: Sequence[str],
        *,
        resume: bool,
        kinds: Mapping[str, str] | None = None,
        allowed: Mapping[str, Sequence[str]] | None = None,
    ) -> None:
        if not columns or columns[0] != "index":
            raise StudyError("the first results column must be 'index'")
        self.path = Path(path)
        self.columns = list(columns)
        self.kinds = {**dict(kinds or {}), "index": INT}
        self.allowed = {k: set(v) for k, v in (allowed or {}).items()}
        self.rows: dict[int, dict[str, Any]] = {}
        self._lines: dict[int, str] = {}  # each row's text, as in the file
        self.dropped_partial = False
        self.duplicates = 0  #: exact repeats dropped on resume
        self.rejected: list[tuple[int, str, str]] = []  #: (line, reason, text) set aside
        self.rerun: set[int] = set()  #: indices whose rows were set aside
        if self.path.exists() and self.path.stat().st_size > 0:
            if not resume:
                raise StudyError(
                    f"{self.path} already holds results; pass --resume to complete that study "
                    "or choose another --out folder"
                )
            self._load()
        else:
            self._create()

    @property
    def rejected_path(self) -> Path:
        """Where rows set aside go: ``results.rejected.csv`` beside ``results.csv``."""
        return self.path.with_name(f"{self.path.stem}.rejected{self.path.suffix}")

    @property
    def repaired(self) -> bool:
        """Whether resuming changed what the file held."""
        return bool(self.dropped_partial or self.duplicates or self.rejected)

    @property
    def repairs(self) -> str:
        """What resuming did to the file, in one line ('' if nothing)."""
        parts = []
        if self.dropped_partial:
            parts.append("dropped a cut last line")
        if self.duplicates:
            parts.append(f"dropped {self.duplicates} exact duplicate row(s)")
        if self.rejected:
            runs = sorted(self.rerun)
            shown = ", ".join(map(str, runs[:8])) + (", …" if len(runs) > 8 else "")
            parts.append(
                f"set aside {len(self.rejected)} damaged or conflicting row(s) into "
                f"{self.rejected_path.name}" + (f" (run(s) {shown} will run again)" if runs else "")
            )
        return f"{self.path.name}: " + "; ".join(parts) if parts else ""

    def _create(self) -> None:
        """A fresh file holding the header, put in place only if none appeared meanwhile."""
        folder = self.path.parent
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=f".{self.path.stem}.", suffix=".tmp", dir=folder)
        tmp = Path(tmp_name)
        try:
            with os.fdopen(fd, "w", newline="") as f:
                f.write(self._line(self.columns))
                f.flush()
                os.fsync(f.fileno())
            os.chmod(tmp, 0o644 & ~umask())
            if self.path.exists():  # an empty file: replace it
                os.replace(tmp, self.path)
            else:
                try:
                    os.link(tmp, self.path)  # fails if another writer made it first
                except FileExistsError:
                    raise StudyError(
                        f"{self.path} appeared while this study started (another process "
                        "writes there); choose another --out folder"
                    ) from None
        finally:
            tmp.unlink(missing_ok=True)
        fsync_dir(folder)

    def _line(self, cells: Iterable[Any]) -> str:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([_cell(c) for c in cells])
        return buf.getvalue()

    def _check(self, cells: list[str]) -> str | None:
        """Why a row is damaged, or None."""
        if len(cells) != len(self.columns):
            return f"{len(cells)} cells, expected {len(self.columns)}"
        for col, text in zip(self.columns, cells, strict=True):
            value = parse_cell(text)
            kind = self.kinds.get(col)
            why = _bad_cell(kind, value) if kind else None
            if why is None and col == "index" and value < 0:
                why = "negative"
            if why is None and col in self.allowed and text not in self.allowed[col]:
                why = f"not one of {sorted(self.allowed[col])}"
            if why is not None:
                return f"{col} {text!r}: {why}"
        return None

    def _load(self) -> None:
        data = self.path.read_bytes()
        good = data.rfind(b"\n") + 1  # bytes up to the last whole line
        if good < len(data):
            self.dropped_partial = True
        try:
            text = data[:good].decode("utf-8", errors="strict")
        except UnicodeDecodeError as exc:
            raise StudyError(
                f"{self.path} is not UTF-8 text ({exc.reason} at byte {exc.start}); it is "
                "damaged (restore it or choose another --out)"
            ) from None
        lines = text.split("\n")[:-1]
        if not lines:
            raise StudyError(f"{self.path} has no header line; remove it or choose another --out")
        header = next(csv.reader([lines[0]]), [])
        if header != self.columns:
            raise StudyError(
                f"{self.path} has columns {header[:6]}... that differ from this study's "
                f"{self.columns[:6]}...; it is a different study (choose another --out)"
            )
        seen: dict[int, tuple[int, str]] = {}  # index -> (line number, text) of its row
        conflicts: dict[int, list[tuple[int, str]]] = {}
        for n, line in enumerate(lines[1:], start=2):
            try:
                cells = next(csv.reader([line]), [])
            except csv.Error as exc:
                self.rejected.append((n, f"unreadable: {exc}", line))
                continue
            why = self._check(cells)
            if why is not None:
                if n == len(lines) and len(cells) < len(self.columns):
                    self.dropped_partial = True  # a cut last line that ends at a newline
                    continue
                index = parse_cell(cells[0]) if cells else None
                if isinstance(index, int) and index >= 0:
                    self.rerun.add(index)  # a run with a damaged row: run it again
                self.rejected.append((n, why, line))
                continue
            index = int(cells[0])
            if index in conflicts:
                conflicts[index].append((n, line))
            elif index in seen:
                if seen[index][1] == line:
                    self.duplicates += 1
                else:
                    conflicts[index] = [seen.pop(index), (n, line)]
            else:
                seen[index] = (n, line)
        for index, versions in conflicts.items():
            self.rerun.add(index)
            for n, line in versions:
                self.rejected.append((n, f"run {index} has {len(versions)} different rows", line))
        self.rerun -= set(seen)  # a bad copy of a run that also has a good row: keep it
        self.rejected.sort()
        for index, (_, line) in sorted(seen.items(), key=lambda item: item[1][0]):
            cells = next(csv.reader([line]))
            self.rows[index] = {c: parse_cell(v) for c, v in zip(self.columns, cells, strict=True)}
            self._lines[index] = line + "\n"
        if self.repaired:
            self._set_aside()
            kept = [seen[i][1] for i in sorted(seen, key=lambda i: seen[i][0])]
            atomic_write_text(self.path, "\n".join([lines[0], *kept]) + "\n")

    def _set_aside(self) -> None:
        """Append the rejected rows to ``results.rejected.csv`` (atomically)."""
        if not self.rejected:
            return
        old = ""
        if self.rejected_path.exists():
            old = self.rejected_path.read_text(encoding="utf-8", errors="replace")
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        if not old:
            w.writerow(["line", "reason", "row"])
        for n, why, line in self.rejected:
            w.writerow([n, why, line])
        atomic_write_text(self.rejected_path, old + buf.getvalue())

    def rewrite_sorted(self) -> None:
        """Rewrite the file atomically with its rows by index (the order of a study that
        ran without interruption)."""
        text = self._line(self.columns) + "".join(self._lines[i] for i in sorted(self.rows))
        atomic_write_text(self.path, text)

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
        for row, line in zip(rows, text, strict=True):
            index = int(row["index"])
            self.rows[index] = {c: parse_cell(_cell(row[c])) for c in self.columns}
            self._lines[index] = line

    def sorted_rows(self) -> list[dict[str, Any]]:
        """Every row, by index."""
        return [self.rows[i] for i in sorted(self.rows)]


def write_table(rows: Sequence[Mapping[str, Any]], path: Path, empty_header: str) -> Path:
    """A summary table as CSV (atomically): the first row's keys as the header
    (``empty_header`` alone if there are no rows), floats written with ``repr`` so they
    read back exactly."""
    keys = list(rows[0]) if rows else [empty_header]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
    return atomic_write_text(path, buf.getvalue())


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
