"""The loop that runs a study: the indices a results file lacks, chunk by chunk.

:func:`execute` sends the chunks of a plan (:mod:`.plans`) to a backend
(:mod:`.backends`), appending each chunk's rows as it arrives, with a progress bar;
:func:`run_study` locks the study folder (:mod:`.lock`), writes the study's definition
first, checks what a resume reads (:class:`~.store.ResultStore`, which logs what it
repaired in one line on the ``deltarobot.studies`` logger) and returns every row. The plans,
their columns and :func:`run_chunk` live in :mod:`.plans` and are importable from here
too.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._compiling import compile_seconds
from ..budget import check_memory
from . import lock as _lock
from . import store as _store
from .backends import Backend, LocalBackend
from .batch import DEFAULT_CHUNK
from .plans import (
    BASE_COLUMNS,
    METRIC_COLUMNS,
    ROW_BYTES,
    SUMMARY_COLUMNS,
    GainPlan,
    MonteCarloPlan,
    Plan,
    Prepared,
    chunks,
    columns,
    metric_values,
    run_chunk,
)

__all__ = [
    "BASE_COLUMNS",
    "METRIC_COLUMNS",
    "STATUSES",
    "SUMMARY_COLUMNS",
    "GainPlan",
    "MonteCarloPlan",
    "Plan",
    "Prepared",
    "Progress",
    "chunks",
    "columns",
    "execute",
    "metric_values",
    "result_kinds",
    "run_chunk",
    "run_study",
]


@dataclass
class Progress:
    """What :func:`execute` did: runs done before and now, wall time, robot-seconds."""

    total: int
    skipped: int
    ran: int = 0
    wall_s: float = 0.0
    simulated_s: float = 0.0
    dropped_partial: bool = False
    repairs: str = ""  #: what resuming repaired in the results file, one line ('' if nothing)
    compile_s: float = 0.0  #: wall time of the chunks that compiled the kernels
    compile_simulated_s: float = 0.0  #: robot-seconds simulated in those chunks

    @property
    def throughput(self) -> float:
        """Simulated robot-seconds per wall-second, leaving out the chunks that compiled
        the kernels (nan when every chunk did)."""
        wall, simulated = self.wall_s - self.compile_s, self.simulated_s - self.compile_simulated_s
        return simulated / wall if wall > 0 and simulated > 0 else math.nan

    def summary(self) -> str:
        """``ran N runs in T s (R simulated robot-seconds per wall-second)``, saying how
        long compiling the kernels took, which the rate leaves out."""
        rate = self.throughput
        text = f"ran {self.ran} runs in {self.wall_s:.1f} s (" + (
            f"{rate:.0f} simulated robot-seconds per wall-second"
            if math.isfinite(rate)
            else "throughput not measured: the only chunk compiled the kernels"
        )
        if self.compile_s > 0:
            text += f"; {self.compile_s:.1f} s of it compiling the kernels, left out of the rate"
        return text + ")"


def execute(
    plan: Plan,
    results: _store.ResultStore,
    backend: Backend | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool = True,
    desc: str = "runs",
) -> Progress:
    """Run every run of ``plan`` that ``results`` lacks, appending rows chunk by chunk.

    Parameters
    ----------
    plan : Plan
    results : ResultStore
        Rows already there are skipped (resume); new ones are appended and fsync-ed per
        chunk.
    backend : Backend, optional
        Where chunks run; default in this process (:class:`LocalBackend`).
    chunk : int
        Runs per batch.
    progress : bool
        Show a tqdm bar (runs done, rate, time left) on stderr.
    desc : str
        Label of the bar.

    Raises
    ------
    StudyError
        A bad chunk size or runs that cannot share a batch.
    """
    from tqdm import tqdm

    backend = backend or LocalBackend()
    done = results.done
    pending = [i for i in range(plan.n_runs) if i not in done]
    report = Progress(plan.n_runs, plan.n_runs - len(pending))
    report.dropped_partial = results.dropped_partial
    report.repairs = results.repairs
    duration = _duration(plan)
    start = time.perf_counter()
    bar = tqdm(
        total=plan.n_runs,
        initial=report.skipped,
        unit="run",
        desc=desc,
        disable=not progress,
        dynamic_ncols=True,
    )
    compiled, chunk_start = compile_seconds(), start
    try:
        for rows in backend.map(plan, chunks(pending, chunk)):
            results.append(rows)
            report.ran += len(rows)
            simulated = sum(
                duration if r["status"] == "ok" else _finite(r["stopped_at_s"]) for r in rows
            )
            report.simulated_s += simulated
            report.wall_s = time.perf_counter() - start
            if compile_seconds() > compiled:  # this chunk compiled the kernels
                compiled = compile_seconds()
                report.compile_s += report.wall_s - (chunk_start - start)
                report.compile_simulated_s += simulated
            chunk_start = time.perf_counter()
            bar.update(len(rows))
            if math.isfinite(report.throughput):
                bar.set_postfix_str(f"{report.throughput:.0f} robot-s/s", refresh=False)
    finally:
        bar.close()
        report.wall_s = time.perf_counter() - start
    return report


def _finite(x: Any) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return 0.0
    return v if math.isfinite(v) else 0.0


def _duration(plan: Plan) -> float:
    base = getattr(plan, "base", None)
    return float(base.duration) if base is not None else 0.0


def result_kinds(plan: Plan) -> tuple[dict[str, str], dict[str, tuple[str, ...]]]:
    """What each results column of ``plan`` must hold (checked on resume): whole numbers
    (index, seed, code), a status, numbers (nan and inf allowed: stop time, metrics) and
    finite numbers (the sampled or swept parameters)."""
    kinds = {c: _store.FINITE for c in plan.param_columns}
    kinds.update({c: _store.NUMBER for c in columns(plan) if c not in kinds})
    kinds.update(
        index=_store.INT,
        seed=_store.INT,
        code=_store.INT,
        status=_store.TEXT,
        reason=_store.TEXT,
        stopped_at_s=_store.NUMBER,
    )
    return kinds, {"status": STATUSES}


#: the values of the ``status`` column
STATUSES = ("ok", "diverged", "invalid")

log = logging.getLogger("deltarobot.studies")


def run_study(
    plan: Plan,
    out: Path,
    kind: str,
    definition: Mapping[str, Any],
    *,
    resume: bool = False,
    backend: Backend | None = None,
    chunk: int = DEFAULT_CHUNK,
    progress: bool = True,
    results_name: str = _store.RESULTS,
    ignore: Sequence[str] = ("n",),
) -> tuple[list[dict[str, Any]], Progress]:
    """Lock ``out``, write ``study.json``, run what ``out/results.csv`` lacks, return
    every row by index.

    On resume, rows that were repaired (see :class:`~.store.ResultStore`) are run
    again, the file is rewritten by index at the end, and the repair is logged (one
    line, warning level, logger ``deltarobot.studies``) and kept in
    :attr:`Progress.repairs`.

    Raises
    ------
    StudyError
        Results exist and ``resume`` is false, ``resume`` finds a different study or a
        damaged ``study.json``.
    StudyLockedError
        Another process is running a study in ``out``.
    ResourceError
        Its rows would need more memory than the budget (``deltarobot.budget``).
    """
    out = Path(out)
    check_memory(  # every row is kept for the summary: before the folder is touched
        ROW_BYTES * plan.n_runs,
        f"a {kind} study of {plan.n_runs:,} runs",
        "give fewer runs (--n, --samples or grid points)",
    )
    with _lock.study_lock(out):
        _store.write_definition(out, kind, definition, resume=resume, ignore=ignore)
        kinds, allowed = result_kinds(plan)
        results = _store.ResultStore(
            out / results_name, columns(plan), resume=resume, kinds=kinds, allowed=allowed
        )
        if results.repairs:
            log.warning("deltarobot %s --resume %s: %s", kind, out, results.repairs)
        report = execute(plan, results, backend, chunk, progress, desc=kind)
        if results.duplicates or results.rejected:
            results.rewrite_sorted()  # reruns were appended last: back to index order
        rows = [r for r in results.sorted_rows() if int(r["index"]) < plan.n_runs]
    return rows, report
