"""The batch engine: many closed loops at once on the compiled path, metrics per run.

:func:`run_jobs` builds each :class:`Job`'s loop specification with
:func:`deltarobot.sim.spec.build_spec`, the function :func:`deltarobot.simulate` uses, and
calls the same compiled loop ``simulate`` calls (``run_one``, or ``run_drive`` with a
drive chain) once per run on as many threads as numba has (``NUMBA_NUM_THREADS``; the
kernels release the GIL), then the compiled pass of :func:`deltarobot.metrics.compute`
right after each run (``summarise``). A batch therefore gives what ``simulate`` gives for
the same scenario (tests check it) and needs no kernel of its own to compile. A run's
series live in a buffer of its own and are dropped after its metrics, so a study keeps no
time series and its memory is one run's series per thread, unless it asks to keep them
(``keep_series``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .. import metrics as _metrics
from .._compiling import first_call, is_first_call
from ..budget import check_memory, run_bytes
from ..control import CompiledController
from ..metrics import Metrics
from ..scenarios import PlantKind, Scenario
from ..sim import _compiled as C
from ..sim._drive_loop import drive_summary
from ..sim.records import (
    LoopSpec,
    MetricGrid,
    Outputs,
    Summaries,
    batch_outputs,
    has_drive,
    new_outputs,
    new_summaries,
)
from ..sim.simulator import short_copy
from ..sim.spec import build_spec, diverged, half_step_reference
from .errors import StudyError

FloatArray = NDArray[np.float64]

#: runs per call of :func:`run_jobs` unless told otherwise (the chunk a study appends at once)
DEFAULT_CHUNK = 32

#: the steady window's start [s] and the convergence tolerance [rad] of a study's metrics
_METRIC_WINDOW = (_metrics.T_STEADY, _metrics.CONVERGENCE_TOL)

#: loop status 0: finished
OK = 0

#: the metric grid of a warm-up call, which its status keeps ``summarise`` from reading
_NO_GRID = MetricGrid(np.zeros(1), np.zeros((1, 3)), *_METRIC_WINDOW)


@dataclass(frozen=True)
class Job:
    """One run of a batch.

    Attributes
    ----------
    index : int
        The run's number in its study.
    scenario : Scenario
        Everything the run needs (plant, controller and gains, disturbance and its phase
        offsets, initial error, sensor).
    """

    index: int
    scenario: Scenario


@dataclass(frozen=True)
class Outcome:
    """What one run gave: status 0 with its metrics, or the loop status and why it stopped."""

    index: int
    status: int
    reason: str = ""
    metrics: Metrics | None = None
    stopped_at_s: float = math.nan
    #: the run's time series when the batch kept them (:data:`SERIES` names), else None
    series: dict[str, FloatArray] | None = None

    @property
    def ok(self) -> bool:
        """Whether the run finished."""
        return self.status == OK


# the fields every run of one batch shares: its runs share one reference and metric grid,
# and a study's chunk is one controller family on one loop
_SHARED = (
    "robot",
    "trajectory",
    "duration",
    "dt",
    "mode",
    "control_period",
    "controller_model",
    "torque_limit",
)


def check_batchable(scenario: Scenario) -> None:
    """Check that ``scenario`` can run on the batch engine.

    Raises
    ------
    StudyError
        A MuJoCo plant, a Python controller, or a run shorter than the metrics' window.
    """
    if scenario.plant is PlantKind.MUJOCO:
        raise StudyError(
            "studies run on the compiled analytic plants (plant.model = 'rigid' or 'lumped'), "
            f"not {scenario.plant.value!r}"
        )
    if not isinstance(scenario.controller, CompiledController):
        raise StudyError(
            "studies need a built-in controller (the compiled path); "
            f"{type(scenario.controller).__name__} is a Python controller"
        )
    if scenario.duration < _metrics.T_STEADY + scenario.dt * (1.0 - 1e-9):
        raise StudyError(
            f"duration {scenario.duration:g} s leaves fewer than two samples in the metrics' "
            f"steady-state window (t >= {_metrics.T_STEADY:g} s); use at least "
            f"{_metrics.T_STEADY + 0.5:g} s"
        )


def _check_shared(jobs: Sequence[Job]) -> Scenario:
    first = jobs[0].scenario
    check_batchable(first)
    ctrl0 = first.controller
    assert isinstance(ctrl0, CompiledController)
    for job in jobs[1:]:
        sc = job.scenario
        check_batchable(sc)
        for name in _SHARED:
            if getattr(sc, name) != getattr(first, name):
                raise StudyError(
                    f"run {job.index}: {name} differs from run {jobs[0].index}'s; the runs of "
                    f"one batch share {', '.join(_SHARED)}"
                )
        ctrl = sc.controller
        assert isinstance(ctrl, CompiledController)
        if ctrl.kind != ctrl0.kind:
            raise StudyError(
                f"run {job.index}: controller {sc.controller_name!r} differs in kind from "
                f"{first.controller_name!r}; a batch runs one controller family"
            )
    return first


def batch_specs(jobs: Sequence[Job]) -> list[LoopSpec]:
    """Each job's loop specification, as ``simulate`` builds it
    (:func:`~deltarobot.sim.spec.build_spec`), on one shared reference.

    Raises
    ------
    StudyError
        No jobs, or jobs that cannot share one batch.
    UnreachableError
        The trajectory leaves the workspace.
    """
    if not jobs:
        raise StudyError("a batch needs at least one run")
    first = _check_shared(jobs)
    ref = half_step_reference(first)
    return [build_spec(job.scenario, ref) for job in jobs]


#: the series a batch keeps of each run when asked (``run_jobs(keep_series=True)``):
#: times [s]; joint angles, rates [rad, rad/s]; torque [N m]; sliding variable; platform
#: position [m]; the references of q and p; with a drive, current [A], voltage [V] and the
#: motor angle at the link [rad]
SERIES = ("t", "q", "dq", "tau", "s", "p", "q_ref", "p_ref")
DRIVE_SERIES = ("current", "voltage", "motor_angle")


def _series(t: FloatArray, q_ref: FloatArray, p_ref: FloatArray, out: Any, i: int, drive: bool
            ) -> dict[str, FloatArray]:  # fmt: skip
    x = out.x[i]
    series = dict(
        t=t, q=x[:, 0:3], dq=x[:, 3:6], tau=out.tau[i], s=out.s[i], p=out.p[i], q_ref=q_ref,
        p_ref=p_ref,
    )  # fmt: skip
    if drive:
        series.update(current=out.i[i], voltage=out.u[i], motor_angle=out.qm[i])
    return series


def run_jobs(jobs: Sequence[Job], keep_series: bool = False) -> list[Outcome]:
    """Run ``jobs`` side by side and return their outcomes, in order.

    Parameters
    ----------
    jobs : sequence of Job
        Runs that share the fields listed in ``_SHARED`` and one controller family;
        the chunk size is ``len(jobs)``. Each run's metrics are computed in a compiled
        pass right after it; no series are kept (memory ~ one run's series,
        ``(N + 1) * (18 + nz) * 8`` bytes, per thread) unless ``keep_series``.
    keep_series : bool
        Keep every run's series (:data:`SERIES`) in its :class:`Outcome` (memory ~ one
        run's series per job).

    Returns
    -------
    list of Outcome
        A run that diverged has its loop status, the time and the reason; it does not
        stop the others.

    Raises
    ------
    StudyError
        The jobs cannot share one batch (see :func:`check_batchable`).
    UnreachableError
        The trajectory leaves the workspace.
    """
    if not jobs:
        return []
    first = jobs[0].scenario
    held = len(jobs) if keep_series else min(len(jobs), numba.get_num_threads())
    drive_rows = any(not job.scenario.drive.ideal for job in jobs)  # + current, voltage
    check_memory(  # before the reference: it alone is most of one run's bytes
        held * run_bytes(first.timing.n_steps, int(first.controller.n_states), drive_rows),
        f"{held} runs of {first.timing.n_steps} steps at once"
        + (" (their series kept)" if keep_series else " (one per thread)"),
        "run smaller chunks (--chunk) or shorter runs"
        if keep_series
        else "run shorter runs or on fewer threads (NUMBA_NUM_THREADS)",
    )
    specs = batch_specs(jobs)
    ref = half_step_reference(first)
    grid = MetricGrid(ref.t[::2].copy(), ref.p[::2].copy(), *_METRIC_WINDOW)
    sums = new_summaries(len(jobs), specs[0].nz)
    drives = [has_drive(spec) for spec in specs]  # each run on its own loop, as simulate
    out = None
    if keep_series:
        out = batch_outputs(specs[0].n_steps, specs[0].nz, len(jobs), any(drives))
    _warm_up(jobs, specs)
    _run_all(specs, grid, sums, out)
    outcomes = []
    for i, job in enumerate(jobs):
        st = int(sums.status[i])
        if st != OK:
            step = int(sums.last_step[i])
            err = diverged(job.scenario, st, step, sums.x_last[i], specs[i].h)
            outcomes.append(Outcome(job.index, st, str(err), None, step * specs[i].h))
            continue
        m = _metrics.from_vector(sums.metrics[i], grid.t_steady, grid.tol)
        if drives[i]:
            summary = drive_summary(
                specs[i].drive, sums.stats[i], sums.current_ends[i], specs[i].substeps
            )
            m = _metrics.with_drive(m, summary, first.duration)
        series = None
        if out is not None:
            series = _series(grid.t, ref.q[::2], grid.p_ref, out, i, drives[i])
        outcomes.append(Outcome(job.index, OK, "", m, first.duration, series))
    return outcomes


def _warm_up(jobs: Sequence[Job], specs: Sequence[LoopSpec]) -> None:
    """Compile (or load from the cache) the loops that ``specs`` run and ``summarise`` on a
    short copy of a run of each (as ``simulate`` does), under the compile notice, so that
    compiling is kept out of the runs and no run waits for it alone."""
    first_of: dict[Any, Scenario] = {}  # each loop the batch calls: the first run on it
    for job, spec in zip(jobs, specs, strict=True):
        first_of.setdefault(C.loop_kernel(spec), job.scenario)
    if not any(is_first_call(k) for k in (*first_of, C.summarise)):
        return
    with first_call(*first_of, C.summarise):
        for kernel, scenario in first_of.items():
            short = short_copy(scenario)
            spec = build_spec(short, half_step_reference(short))
            out = new_outputs(spec.n_steps, spec.nz, has_drive(spec))
            kernel(spec, out)
            # as for a run that failed (status 1): summarise compiles whole, reads no grid
            C.summarise(spec, out, _NO_GRID, new_summaries(1, spec.nz), 0, 1, 0)


def _run_all(
    specs: Sequence[LoopSpec], grid: MetricGrid, sums: Summaries, series: Outputs | None
) -> None:
    """Each run ``b`` of ``specs`` on its loop (``loop_kernel``), then ``summarise`` into row
    ``b`` of ``sums``, on ``numba.get_num_threads()`` threads (the kernels release the
    GIL; one run after another with ``NUMBA_DISABLE_JIT=1``, where NumPy's one generator
    would mix the runs' noise), each run into its rows of ``series`` (a run axis) or, when
    None, a zeroed buffer of its own."""

    def run(b: int) -> None:
        spec = specs[b]
        if series is None:
            out = new_outputs(spec.n_steps, spec.nz, has_drive(spec))
        else:
            out = Outputs(*(field[b] for field in series))
        status, last_step = C.loop_kernel(spec)(spec, out)
        C.summarise(spec, out, grid, sums, b, status, last_step)

    compiled = hasattr(C.run_one, "signatures")  # False under NUMBA_DISABLE_JIT
    threads = min(numba.get_num_threads() if compiled else 1, len(specs))
    if threads <= 1:
        for b in range(len(specs)):
            run(b)
        return
    pool = ThreadPoolExecutor(threads, thread_name_prefix="deltarobot-batch")
    try:
        for _ in pool.map(run, range(len(specs))):
            pass
    finally:  # an interrupt: the queued runs are dropped, the running ones end
        pool.shutdown(wait=True, cancel_futures=True)
