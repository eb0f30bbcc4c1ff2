"""The result of one simulation: time series, metrics and how to save them."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import metrics as _metrics
from ..robot import DeltaRobot

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time series of one closed-loop run, time-major.

    Attributes
    ----------
    t : (N,) [s]; q, dq : (N, 3) joint angles [rad] and rates [rad/s];
    q_ref, dq_ref : (N, 3) joint reference; tau : (N, 3) applied joint torque [N m];
    p, p_ref : (N, 3) platform position and its reference [m];
    s : (N, 3) sliding variable (tracking error for controllers without one);
    z : (N, n) controller internal states (e.g. ANFTSMC's adaptive estimates);
    state_names : names of the columns of ``z``; robot : the nominal robot;
    info : settings and timings (scenario name, controller, plant, wall time [s]).
    """

    t: FloatArray
    q: FloatArray
    dq: FloatArray
    q_ref: FloatArray
    dq_ref: FloatArray
    tau: FloatArray
    p: FloatArray
    p_ref: FloatArray
    s: FloatArray
    z: FloatArray
    state_names: tuple[str, ...]
    robot: DeltaRobot
    info: dict[str, Any] = field(default_factory=dict)

    @cached_property
    def metrics(self) -> _metrics.Metrics:
        """The run's :class:`~deltarobot.metrics.Metrics` (computed once)."""
        return _metrics.compute(self.t, self.q, self.q_ref, self.dq, self.tau, self.p, self.p_ref)

    @property
    def e(self) -> FloatArray:
        """Joint tracking error ``q - q_ref`` [rad], (N, 3)."""
        return self.q - self.q_ref

    def columns(self) -> dict[str, FloatArray]:
        """Every time series as named 1-D columns, in the order of ``timeseries.csv``."""
        cols: dict[str, FloatArray] = {"t": self.t}
        for name, arr in (
            ("q", self.q),
            ("q{}_ref", self.q_ref),
            ("dq", self.dq),
            ("dq{}_ref", self.dq_ref),
            ("tau", self.tau),
            ("s", self.s),
        ):
            for j in range(3):
                key = name.format(j + 1) if "{}" in name else f"{name}{j + 1}"
                cols[key] = arr[:, j]
        for j, axis in enumerate("xyz"):
            cols[axis] = self.p[:, j]
        for j, axis in enumerate("xyz"):
            cols[f"{axis}_ref"] = self.p_ref[:, j]
        for j, name in enumerate(self.state_names):
            cols[name if name not in cols else f"z_{name}"] = self.z[:, j]
        return cols

    def to_csv(self, path: str | Path) -> Path:
        """Write ``timeseries.csv`` (SI units: s, rad, rad/s, N m, m) and return its path."""
        path = Path(path)
        cols = self.columns()
        data = np.column_stack(list(cols.values()))
        tmp = path.with_suffix(".csv.part")
        with tmp.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(cols.keys())
            writer.writerows([f"{v:.10g}" for v in row] for row in data)
        tmp.replace(path)
        return path

    def save(self, directory: str | Path) -> Path:
        """Write ``timeseries.csv``, ``metrics.json`` and ``robot.json`` into ``directory``."""
        metrics = self.metrics.to_dict()  # first: a run too short for them writes nothing
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        self.to_csv(out / "timeseries.csv")
        write_json(out / "metrics.json", {**metrics, "info": self.info})
        write_json(out / "robot.json", dataclasses.asdict(self.robot))
        return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    return value


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` as strict JSON (inf as the string "inf"), atomically."""
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(json.dumps(_jsonable(data), indent=2) + "\n")
    tmp.replace(path)
