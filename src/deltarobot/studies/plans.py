"""Plans (which runs a study has), the rows they give, and the running of one chunk.

A *plan* maps a run index to a :class:`~deltarobot.studies.batch.Job` and the
parameter columns of its row; it is plain, picklable data, so a backend
(:mod:`.backends`) can send it to other processes or machines and run any chunk of
indices there with :func:`run_chunk`. The loop over chunks is :mod:`.runner`'s.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from .._validate import integer
from ..budget import check_memory, run_bytes
from ..control import CompiledController
from ..errors import DeltaRobotError
from ..metrics import Metrics
from ..scenarios import Scenario
from .batch import Job, Outcome, check_batchable, run_jobs
from .errors import StudyError, study_seed
from .gains import check_keys, scenario_with_gains
from .sampling import VarySpec, check_specs, parameter_columns, sample
from .series import save_series

#: the columns every results file starts with
BASE_COLUMNS = ["index", "seed", "status", "code", "stopped_at_s", "reason"]

_LISTS = {
    "rms_joint_error_rad": ("1", "2", "3"),
    "rms_xyz_error_m": ("x", "y", "z"),
    "max_joint_error_rad": ("1", "2", "3"),
    "max_xyz_error_m": ("x", "y", "z"),
    "peak_torque_Nm": ("1", "2", "3"),
    "peak_steady_torque_Nm": ("1", "2", "3"),
    "rms_torque_Nm": ("1", "2", "3"),
}
_SCALARS = ("convergence_time_s", "chattering_Nm_per_s", "control_energy_J")

#: summaries over the joints, the ones studies rank and tune by
SUMMARY_COLUMNS = [
    "rms_joint_error_rad",
    "max_joint_error_rad",
    "peak_torque_Nm",
    "peak_steady_torque_Nm",
]

#: every metric column of a results file (per-joint / per-axis values, then summaries)
METRIC_COLUMNS = [
    *(f"{name}_{suffix}" for name, suffixes in _LISTS.items() for suffix in suffixes),
    *_SCALARS,
    *SUMMARY_COLUMNS,
]


_DRIVE_LISTS = {"peak_current_A": ("1", "2", "3"), "rms_current_A": ("1", "2", "3")}
_DRIVE_SCALARS = ("electrical_energy_J", "copper_loss_J", "shaft_work_J")

#: the drive's metric columns, after :data:`METRIC_COLUMNS` in a study of a scenario with
#: a drive (docs/drive.md): per joint, the energies over the run, and the largest peak and
#: RMS currents over the joints
DRIVE_METRIC_COLUMNS = [
    *(f"{name}_{suffix}" for name, suffixes in _DRIVE_LISTS.items() for suffix in suffixes),
    *_DRIVE_SCALARS,
    *_DRIVE_LISTS,
]


#: about what one run of a study keeps in memory: its row of results and its index
ROW_BYTES = 4096


def has_drive(plan: Plan) -> bool:
    """Whether ``plan``'s scenario has a real drive (its results gain the drive's columns)."""
    base = getattr(plan, "base", None)
    return isinstance(base, Scenario) and not base.drive.ideal


def metric_columns(plan: Plan) -> list[str]:
    """The metric columns of ``plan``'s results: :data:`METRIC_COLUMNS`, then the drive's
    (:data:`DRIVE_METRIC_COLUMNS`) when its scenario has a drive."""
    return [*METRIC_COLUMNS, *(DRIVE_METRIC_COLUMNS if has_drive(plan) else ())]


def metric_values(m: Metrics | None, drive: bool = False) -> dict[str, float]:
    """A run's metrics as the results' columns (``nan`` for a run without metrics).

    The summaries are the RMS over the joints of the per-joint RMS errors (the RMS of
    all three joint errors together), the largest per-joint maximum error and the
    largest per-joint peak torques (whole run, and over the steady window). With
    ``drive``, the drive's columns follow (``nan`` where ``m`` has no drive metrics).
    """
    out = _base_values(m)
    if drive:
        out.update(_drive_values(m))
    return out


def _per_joint(m: Metrics, lists: Mapping[str, tuple[str, ...]]) -> dict[str, float]:
    """The per-joint (or per-axis) columns ``<name>_<suffix>`` of ``m``'s list metrics."""
    out: dict[str, float] = {}
    for name, suffixes in lists.items():
        values: list[float] = getattr(m, name)
        for value, suffix in zip(values, suffixes, strict=True):
            out[f"{name}_{suffix}"] = float(value)
    return out


def _drive_values(m: Metrics | None) -> dict[str, float]:
    if m is None or m.peak_current_A is None or m.rms_current_A is None:
        return dict.fromkeys(DRIVE_METRIC_COLUMNS, math.nan)
    out = _per_joint(m, _DRIVE_LISTS)
    for name in _DRIVE_SCALARS:
        value = getattr(m, name)
        out[name] = math.nan if value is None else float(value)
    for name in _DRIVE_LISTS:
        out[name] = float(max(getattr(m, name)))
    return out


def _base_values(m: Metrics | None) -> dict[str, float]:
    if m is None:
        return dict.fromkeys(METRIC_COLUMNS, math.nan)
    out = _per_joint(m, _LISTS)
    for name in _SCALARS:
        out[name] = float(getattr(m, name))
    out["rms_joint_error_rad"] = float(np.sqrt(np.mean(np.square(m.rms_joint_error_rad))))
    out["max_joint_error_rad"] = float(max(m.max_joint_error_rad))
    out["peak_torque_Nm"] = float(max(m.peak_torque_Nm))
    out["peak_steady_torque_Nm"] = float(max(m.peak_steady_torque_Nm))
    return out


@dataclass(frozen=True)
class Prepared:
    """A run ready to go: its job, or the reason it cannot run (``job`` None)."""

    index: int
    seed: int
    params: dict[str, Any]
    job: Job | None
    reason: str = ""


class Plan(Protocol):
    """Which runs a study has; picklable."""

    @property
    def n_runs(self) -> int:
        """Number of runs, indices ``0 … n_runs - 1``."""
        ...

    @property
    def param_columns(self) -> list[str]:
        """Columns of the sampled or swept parameters, in order."""
        ...

    def prepare(self, index: int) -> Prepared:
        """Run ``index``: its job, seed and parameters."""
        ...


def columns(plan: Plan) -> list[str]:
    """The results' columns of ``plan`` (the drive's metrics last, if it has a drive)."""
    return [*BASE_COLUMNS, *plan.param_columns, *metric_columns(plan)]


@dataclass(frozen=True)
class MonteCarloPlan:
    """``n`` runs of ``base`` with parameters drawn by ``specs`` from ``seed``.

    Raises
    ------
    StudyError
        ``n`` < 1, or ``base``/``specs`` cannot run as a batch study.
    """

    base: Scenario
    specs: tuple[VarySpec, ...]
    seed: int
    n: int

    def __post_init__(self) -> None:
        integer(self.n, "--n", low=1, error=StudyError)
        study_seed(self.seed)
        check_batchable(self.base)
        check_specs(self.base, self.specs)

    @property
    def n_runs(self) -> int:
        return self.n

    @property
    def param_columns(self) -> list[str]:
        return parameter_columns(self.base, self.specs)

    def prepare(self, index: int) -> Prepared:
        s = sample(self.base, self.specs, self.seed, index)
        return Prepared(index, s.seed, s.values, Job(index, s.scenario))


@dataclass(frozen=True)
class GainPlan:
    """Gain points × Monte Carlo samples: run ``i`` is point ``i // m``, sample ``i % m``.

    Every point sees the same samples (common random numbers: sample ``j`` of every
    point is run ``j`` of the Monte Carlo study with the same seed and ``specs``), so
    points differ by their gains only.

    Raises
    ------
    StudyError
        No points, ``n_samples`` < 1, an unknown gain key, or a base that cannot run.
    """

    base: Scenario
    controller_name: str
    controller: CompiledController
    points: tuple[tuple[tuple[str, float], ...], ...]
    specs: tuple[VarySpec, ...] = ()
    seed: int = 0
    n_samples: int = 1
    keys: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if not self.points:
            raise StudyError("a gain study needs at least one gain point")
        integer(self.n_samples, "--samples", low=1, error=StudyError)
        study_seed(self.seed)
        keys = tuple(dict(self.points[0]))
        for point in self.points:
            check_keys(self.controller, self.controller_name, dict(point))
            if tuple(dict(point)) != keys:
                raise StudyError("every gain point must set the same keys")
        object.__setattr__(self, "keys", keys)
        check_batchable(self.base)
        check_specs(self.base, self.specs)

    @classmethod
    def from_points(
        cls,
        base: Scenario,
        controller_name: str,
        controller: CompiledController,
        points: Sequence[Mapping[str, float]],
        specs: Sequence[VarySpec] = (),
        seed: int = 0,
        n_samples: int = 1,
    ) -> GainPlan:
        """Build from gain dictionaries (see the class for the errors)."""
        pts = tuple(tuple((k, float(v)) for k, v in p.items()) for p in points)
        return cls(base, controller_name, controller, pts, tuple(specs), seed, n_samples)

    @property
    def n_runs(self) -> int:
        return len(self.points) * self.n_samples

    @property
    def param_columns(self) -> list[str]:
        return ["point", "sample", *self.keys, *parameter_columns(self.base, self.specs)]

    def point(self, p: int) -> dict[str, float]:
        """Gains of point ``p``."""
        return dict(self.points[p])

    def prepare(self, index: int) -> Prepared:
        p, j = divmod(index, self.n_samples)
        gains = self.point(p)
        s = sample(self.base, self.specs, self.seed, j)
        params = {"point": p, "sample": j, **gains, **s.values}
        try:
            sc = scenario_with_gains(s.scenario, self.controller_name, self.controller, gains)
        except (ValueError, DeltaRobotError) as exc:
            return Prepared(index, s.seed, params, None, f"invalid gains: {exc}")
        sc = dataclasses.replace(sc, name=f"{self.base.name}-p{p}-s{j}")
        return Prepared(index, s.seed, params, Job(index, sc))


def _row(prep: Prepared, outcome: Outcome | None, drive: bool = False) -> dict[str, Any]:
    if outcome is None:
        status, code, stopped, reason, m = "invalid", -1, math.nan, prep.reason, None
    elif outcome.ok:
        status, code, stopped, reason, m = "ok", 0, outcome.stopped_at_s, "", outcome.metrics
    else:
        status, code = "diverged", outcome.status
        stopped, reason, m = outcome.stopped_at_s, outcome.reason, None
    return {
        "index": prep.index,
        "seed": prep.seed,
        "status": status,
        "code": code,
        "stopped_at_s": stopped,
        "reason": reason,
        **prep.params,
        **metric_values(m, drive),
    }


def run_chunk(
    plan: Plan, indices: Sequence[int], series_dir: Path | None = None
) -> list[dict[str, Any]]:
    """Run the runs ``indices`` of ``plan`` in one batch; their rows, in order. With
    ``series_dir`` each finished run's series are written there first
    (:mod:`.series`).

    Raises
    ------
    StudyError
        The runs cannot share a batch.
    """
    prepared = [plan.prepare(int(i)) for i in indices]
    jobs = [p.job for p in prepared if p.job is not None]
    if series_dir is not None and jobs:  # every group's series live until they are saved
        first = jobs[0].scenario
        check_memory(
            len(jobs) * run_bytes(first.timing.n_steps, int(first.controller.n_states), True),
            f"the series of {len(jobs)} runs of {first.timing.n_steps} steps",
            "run smaller chunks (--chunk) or shorter runs",
        )
    outcomes = {o.index: o for o in run_jobs(jobs, series_dir is not None)}
    if series_dir is not None:
        for outcome in outcomes.values():
            save_series(series_dir, outcome)
    drive = has_drive(plan)
    return [_row(p, outcomes.get(p.index), drive) for p in prepared]


def chunks(indices: Sequence[int], size: int) -> list[list[int]]:
    """``indices`` cut into consecutive chunks of at most ``size``.

    Raises
    ------
    StudyError
        ``size`` < 1.
    """
    integer(size, "--chunk", low=1, error=StudyError)
    return [list(indices[i : i + size]) for i in range(0, len(indices), size)]
