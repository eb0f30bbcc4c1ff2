"""The run folder: the files a run leaves on disk, how they are written and read back.

========================  ===============================================================
file                      content
========================  ===============================================================
``timeseries.csv``        a header row, then one row per sample (comma separated, SI
                          units: s, rad, rad/s, N m, m); columns ``t``, then the series
                          of :data:`SERIES` in that order, then one per controller state.
                          Floats are written as ``repr`` writes them (the shortest text
                          that reads back to the same float64), so a reader gets every
                          value bit for bit.
``metrics.json``          the run's metrics and, under ``"info"``, its settings and timings
``robot.json``            the fields of the :class:`~deltarobot.robot.DeltaRobot`
                          (``dataclasses.asdict``)
``scenario.toml``         the scenario that ran (written by ``deltarobot run``)
========================  ===============================================================

JSON has no infinity: ±inf is written as the string ``"inf"`` / ``"-inf"`` and NaN as
``null`` (:func:`json_value`); the readers turn those strings back into floats.

Every file is written whole or not at all: to ``<name>.part`` first, then renamed
(:func:`atomic_path`, :func:`save_figure`; docs/guarantees.md).
:func:`write_run` writes the data files, :func:`read_run` reads them back;
:func:`read_table` and :func:`read_robot` are the readers of one file each, lenient
enough for hand-made folders (comment lines, extra columns, numbers as strings).
Malformed folders raise :class:`~deltarobot.errors.ScenarioError` naming the file.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._atomic import PART as PART  # the atomic writes, re-exported: run_folder.write_text
from ._atomic import atomic_path, write_text
from ._atomic import fsync_dir as fsync_dir
from ._atomic import save_figure as save_figure
from .errors import ScenarioError
from .robot import DeltaRobot

FloatArray = NDArray[np.float64]

TIMESERIES_FILE = "timeseries.csv"
METRICS_FILE = "metrics.json"
ROBOT_FILE = "robot.json"
SCENARIO_FILE = "scenario.toml"

#: the (N, 3) series of a result, in the order of ``timeseries.csv``, with their columns
SERIES: tuple[tuple[str, tuple[str, str, str]], ...] = (
    ("q", ("q1", "q2", "q3")),
    ("q_ref", ("q1_ref", "q2_ref", "q3_ref")),
    ("dq", ("dq1", "dq2", "dq3")),
    ("dq_ref", ("dq1_ref", "dq2_ref", "dq3_ref")),
    ("tau", ("tau1", "tau2", "tau3")),
    ("s", ("s1", "s2", "s3")),
    ("p", ("x", "y", "z")),
    ("p_ref", ("x_ref", "y_ref", "z_ref")),
)
_FIXED = ("t", *(c for _, cols in SERIES for c in cols))
#: the drive chain's (N, 3) series (docs/drive.md), written after :data:`SERIES` by a run
#: with a drive: winding current [A], voltage [V], motor angle over the ratio [rad]
DRIVE_SERIES: tuple[tuple[str, tuple[str, str, str]], ...] = (
    ("current", ("i1", "i2", "i3")),
    ("voltage", ("u1", "u2", "u3")),
    ("motor_angle", ("qm1", "qm2", "qm3")),
)
_DRIVE = tuple(c for _, cols in DRIVE_SERIES for c in cols)
#: the SI unit of each series of :data:`SERIES` and :data:`DRIVE_SERIES` (``s``: see
#: :func:`sliding_unit`)
UNITS: dict[str, str] = {
    "t": "s",
    "q": "rad",
    "q_ref": "rad",
    "dq": "rad/s",
    "dq_ref": "rad/s",
    "tau": "N m",
    "p": "m",
    "p_ref": "m",
    "current": "A",
    "voltage": "V",
    "motor_angle": "rad",
}


def sliding_unit(controller: str) -> str:
    """The unit of the sliding variable ``s`` of a run of ``controller`` (its name as a
    run reports it): rad/s for the CSMC surface, rad for the terminal surfaces and the
    baselines' tracking error, ``""`` for a controller written in Python (unknown)."""
    if controller.startswith("csmc"):
        return "rad/s"
    known = ("rnftsmc", "anftsmc", "pd", "computed-torque")
    return "rad" if controller.startswith(known) else ""


def column_units(columns: Iterable[str], controller: str) -> dict[str, str]:
    """The unit of each column of a ``timeseries.csv`` of a run of ``controller``;
    ``""`` for the controller's states (their units depend on the law)."""
    units = {"t": UNITS["t"]}
    for name, keys in (*SERIES, *DRIVE_SERIES):
        unit = sliding_unit(controller) if name == "s" else UNITS[name]
        units.update(dict.fromkeys(keys, unit))
    return {c: units.get(c, "") for c in columns}


# --- encoding ---------------------------------------------------------------------------


def inf_as_text(value: Any) -> Any:
    """``value`` with ±inf as ``"inf"`` / ``"-inf"``, anything else as it is.

    JSON and the scenario files spell infinity so (JSON has none; a scenario's
    ``torque_limit = "inf"`` reads better than TOML's bare ``inf``).
    """
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return value


def inf_from_text(value: Any) -> Any:
    """The inverse of :func:`inf_as_text`: ``"inf"`` / ``"-inf"`` as floats, else ``value``."""
    return float(value) if isinstance(value, str) and value in ("inf", "-inf") else value


def json_value(value: Any) -> Any:
    """``value`` as strict JSON data: ±inf as ``"inf"`` / ``"-inf"``, NaN as ``None``.

    Dictionaries, lists and tuples are converted element by element, NumPy scalars
    become Python numbers.
    """
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: json_value(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_value(v) for v in value]
    if isinstance(value, np.generic):
        return json_value(value.item())
    return inf_as_text(value)


def _from_json(value: Any) -> Any:
    """The inverse of :func:`json_value` for what it can restore: ``"inf"`` strings."""
    if isinstance(value, dict):
        return {k: _from_json(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_from_json(v) for v in value]
    return inf_from_text(value)


# --- writing ----------------------------------------------------------------------------


def write_json(path: str | Path, data: Mapping[str, Any]) -> Path:
    """Write ``data`` as strict JSON (see :func:`json_value`), atomically."""
    return write_text(path, json.dumps(json_value(dict(data)), indent=2) + "\n")


def write_table(path: str | Path, columns: Mapping[str, ArrayLike]) -> Path:
    """Write named 1-D columns of equal length as a CSV table, atomically.

    Values are written with ``repr``, so :func:`read_table` gets the same float64 back.
    """
    path = Path(path)
    data = np.column_stack([np.asarray(v, dtype=float) for v in columns.values()])
    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns.keys())
        writer.writerows(data.tolist())  # Python floats: the csv module writes repr()
    return path


def timeseries_columns(
    t: FloatArray,
    series: Mapping[str, FloatArray],
    z: FloatArray,
    state_names: tuple[str, ...],
) -> dict[str, FloatArray]:
    """The columns of ``timeseries.csv``: ``t``, each of :data:`SERIES`, those of
    :data:`DRIVE_SERIES` that ``series`` holds, the states.

    A state whose name is already a column is written as ``z_<name>``.
    """
    cols: dict[str, FloatArray] = {"t": t}
    for name, keys in (*SERIES, *DRIVE_SERIES):
        if name not in series:
            continue
        for j, key in enumerate(keys):
            cols[key] = series[name][:, j]
    for j, name in enumerate(state_names):
        cols[name if name not in cols else f"z_{name}"] = z[:, j]
    return cols


def write_run(
    directory: str | Path,
    columns: Mapping[str, ArrayLike],
    metrics: Mapping[str, Any],
    info: Mapping[str, Any],
    robot: DeltaRobot,
) -> Path:
    """Write ``timeseries.csv``, ``metrics.json`` and ``robot.json`` into ``directory``.

    The directory is created; the return value is its path.
    """
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / TIMESERIES_FILE, columns)
    write_json(out / METRICS_FILE, {**metrics, "info": info})
    write_json(out / ROBOT_FILE, dataclasses.asdict(robot))
    return out


# --- reading ----------------------------------------------------------------------------


def _existing(path: Path) -> Path:
    if not path.is_file():
        raise ScenarioError(f"run directory {path.parent}: missing file {path.name}")
    return path


def read_json(path: str | Path) -> dict[str, Any]:
    """A JSON object from ``path``, with ``"inf"`` strings read back as floats.

    Raises
    ------
    ScenarioError
        The file is missing, not JSON, or not a JSON object.
    """
    path = _existing(Path(path))
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ScenarioError(f"{path}: not readable as JSON: {exc}") from None
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: expected a JSON object")
    return data


def read_robot(path: str | Path) -> DeltaRobot:
    """The robot saved in a ``robot.json``.

    ``torque_limit`` may be ``null`` or a string such as ``"inf"`` (JSON has no infinity);
    other fields may be numeric strings too. Keys that are not DeltaRobot fields are
    ignored with a warning.

    Raises
    ------
    ScenarioError
        The file is missing or not JSON, a field is missing, or the values do not make
        a valid robot (the message names the file and the field).
    """
    path = Path(path)
    data = read_json(path)
    known = {f.name for f in dataclasses.fields(DeltaRobot)}
    extra = sorted(set(data) - known)
    if extra:
        warnings.warn(f"{path}: ignoring unknown keys {extra}", stacklevel=2)
    kwargs: dict[str, Any] = {}
    for name, value in data.items():
        if name not in known:
            continue
        if name == "torque_limit" and value is None:
            value = math.inf
        elif isinstance(value, str) and name != "name":
            try:
                value = float(value)
            except ValueError:
                raise ScenarioError(
                    f"{path}: field {name!r} must be a number, got {value!r}"
                ) from None
        kwargs[name] = value
    try:
        return DeltaRobot(**kwargs)
    except (TypeError, ValueError) as exc:  # TypeError: a required field is missing
        raise ScenarioError(f"{path}: {exc}") from None


def read_table(path: str | Path) -> dict[str, FloatArray]:
    """The columns of a CSV table with a header row, by name, in the file's order.

    Blank lines and lines starting with ``#`` before the header are skipped; so are
    ``#`` comments in the body.

    Raises
    ------
    ScenarioError
        The file is missing or empty, a value is not a number, there are no data rows,
        or the header and the data have different numbers of columns.
    """
    path = _existing(Path(path))
    with path.open(encoding="utf-8") as fh:
        header = ""
        n_skip = 0
        for line in fh:
            n_skip += 1
            if line.strip() and not line.lstrip().startswith("#"):
                header = line
                break
    if not header:
        raise ScenarioError(f"{path}: empty file, expected a header row")
    names = [h.strip() for h in header.strip().split(",")]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # an empty body is reported below
            table = np.loadtxt(path, delimiter=",", skiprows=n_skip, ndmin=2, comments="#")
    except ValueError as exc:
        raise ScenarioError(f"{path}: not a numeric CSV table: {exc}") from None
    if table.shape[0] == 0:
        raise ScenarioError(f"{path}: no data rows after the header")
    if table.shape[1] != len(names):
        raise ScenarioError(
            f"{path}: the header has {len(names)} columns, the data {table.shape[1]}"
        )
    return {name: np.ascontiguousarray(table[:, k]) for k, name in enumerate(names)}


def require_columns(
    path: Path, columns: Mapping[str, FloatArray], required: tuple[str, ...]
) -> None:
    """Raise :class:`ScenarioError` naming the ``required`` columns missing from ``path``."""
    missing = [c for c in required if c not in columns]
    if missing:
        raise ScenarioError(
            f"{path}: missing column(s) {', '.join(missing)}; required: {', '.join(required)}"
        )


@dataclass(frozen=True)
class RunRecord:
    """The data files of a run folder, decoded (the fields of a ``SimulationResult``).

    Attributes
    ----------
    t : (N,) [s]; series : each name of :data:`SERIES` to its (N, 3) array;
    z : (N, n) controller states; state_names : their names; robot; info.
    """

    t: FloatArray
    series: dict[str, FloatArray]
    z: FloatArray
    state_names: tuple[str, ...]
    robot: DeltaRobot
    info: dict[str, Any]


def read_run(directory: str | Path) -> RunRecord:
    """Read back what :func:`write_run` wrote into ``directory``.

    The columns after those of :data:`SERIES` are the controller states; a column
    ``z_<name>`` whose ``<name>`` is an earlier column is the state ``<name>``.

    Raises
    ------
    ScenarioError
        The directory or one of its files is missing or malformed (the message names
        the file, and a missing column by name).
    """
    run_dir = Path(directory)
    if not run_dir.is_dir():
        what = "is a file, not a run folder" if run_dir.exists() else "does not exist"
        raise ScenarioError(f"run directory {run_dir} {what}")
    csv_path = run_dir / TIMESERIES_FILE
    cols = read_table(csv_path)
    require_columns(csv_path, cols, _FIXED)
    robot = read_robot(run_dir / ROBOT_FILE)
    metrics_path = run_dir / METRICS_FILE
    info = read_json(metrics_path).get("info", {})
    if not isinstance(info, dict):
        raise ScenarioError(f"{metrics_path}: 'info' must be a JSON object, got {info!r}")
    fixed = _FIXED + (_DRIVE if all(c in cols for c in _DRIVE) else ())
    written = [c for c in cols if c not in fixed]  # the states, as timeseries_columns names them
    names = [
        c[2:] if c.startswith("z_") and (c[2:] in fixed or c[2:] in written[:k]) else c
        for k, c in enumerate(written)
    ]
    states = [cols[c] for c in written]
    n = cols["t"].size
    return RunRecord(
        t=cols["t"],
        series={
            name: np.stack([cols[k] for k in keys], axis=1)
            for name, keys in (*SERIES, *DRIVE_SERIES)
            if keys[0] in fixed
        },
        z=np.stack(states, axis=1) if states else np.empty((n, 0)),
        state_names=tuple(names),
        robot=robot,
        info=_from_json(info),
    )
