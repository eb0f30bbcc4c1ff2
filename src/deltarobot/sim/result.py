"""The result of one simulation: time series, metrics and how to save them."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import metrics as _metrics
from .. import run_folder
from ..errors import MissingExtraError
from ..robot import DeltaRobot

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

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
    current: FloatArray | None = None
    voltage: FloatArray | None = None
    motor_angle: FloatArray | None = None

    @cached_property
    def metrics(self) -> _metrics.Metrics:
        """The run's :class:`~deltarobot.metrics.Metrics` (computed once), with the drive's
        current and energies when the run had a drive (from ``info["drive"]``)."""
        m = _metrics.compute(self.t, self.q, self.q_ref, self.dq, self.tau, self.p, self.p_ref)
        drive = self.info.get("drive")
        return m if drive is None else _metrics.with_drive(m, drive, self.duration)

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def e(self) -> FloatArray:
        """Joint tracking error ``q - q_ref`` [rad], (N, 3)."""
        return self.q - self.q_ref

    def columns(self) -> dict[str, FloatArray]:
        """Every time series as named 1-D columns, in the order of ``timeseries.csv``."""
        series = {
            name: value
            for name, _ in (*run_folder.SERIES, *run_folder.DRIVE_SERIES)
            if (value := getattr(self, name)) is not None
        }
        return run_folder.timeseries_columns(self.t, series, self.z, self.state_names)

    def to_dataframe(self) -> pd.DataFrame:
        """The time series as a pandas DataFrame: indexed by ``t`` [s], the columns of
        ``timeseries.csv`` (same names, same SI values), each column's unit in
        ``df.attrs["units"]`` (e.g. ``{"q1": "rad", "tau1": "N m", ...}``; ``""`` for the
        controller's states) and ``df.attrs["info"]`` the run's info.

        Raises
        ------
        MissingExtraError
            pandas is not installed (the ``notebook`` extra).
        """
        try:
            import pandas as pd
        except ImportError:
            raise MissingExtraError(
                "to_dataframe() needs pandas: pip install 'deltarobot[notebook]'"
            ) from None
        cols = self.columns()
        t = cols.pop("t")
        df = pd.DataFrame(cols, index=pd.Index(t, name="t"))
        controller = str(self.info.get("controller", ""))
        df.attrs["units"] = run_folder.column_units(["t", *cols], controller)
        df.attrs["info"] = dict(self.info)
        return df

    def plot(self, kind: str = "joint_errors", **options: Any) -> Figure:
        """The figure ``kind`` of this run (``deltarobot.report.figures.PLOTS``:
        ``joint_tracking``, ``joint_errors``, ``torques``, ``paths``, ``xyz_errors``,
        ``sliding_variables``, ``adaptive_estimates``) as a matplotlib Figure; ``options``
        go to the plot function, e.g. ``ax=`` to draw into axes of your own."""
        from ..report.figures import plot

        return plot(self, kind, **options)

    def to_csv(self, path: str | Path) -> Path:
        """Write ``timeseries.csv`` (SI units: s, rad, rad/s, N m, m) and return its path.

        Floats are written exactly (``repr``): :func:`load_run` reads back the same values.
        """
        return run_folder.write_table(path, self.columns())

    def save(self, directory: str | Path) -> Path:
        """Write ``timeseries.csv``, ``metrics.json`` and ``robot.json`` into ``directory``.

        Returns the directory; :func:`load_run` reads it back. The format is described
        in :mod:`deltarobot.run_folder`.
        """
        metrics = self.metrics.to_dict()  # first: a run too short for them writes nothing
        return run_folder.write_run(directory, self.columns(), metrics, self.info, self.robot)


def load_run(directory: str | Path) -> SimulationResult:
    """The result saved in a run folder by :meth:`SimulationResult.save` (or ``deltarobot run``).

    Equal to the result that wrote it: the same time series bit for bit, the same robot,
    state names and info.

    Raises
    ------
    ScenarioError
        The folder or one of ``timeseries.csv``, ``metrics.json``, ``robot.json`` is
        missing or malformed; the message names the file.
    """
    rec = run_folder.read_run(directory)
    series = rec.series
    return SimulationResult(
        t=rec.t,
        q=series["q"],
        dq=series["dq"],
        q_ref=series["q_ref"],
        dq_ref=series["dq_ref"],
        tau=series["tau"],
        p=series["p"],
        p_ref=series["p_ref"],
        s=series["s"],
        z=rec.z,
        state_names=rec.state_names,
        robot=rec.robot,
        info=rec.info,
        current=series.get("current"),
        voltage=series.get("voltage"),
        motor_angle=series.get("motor_angle"),
    )
