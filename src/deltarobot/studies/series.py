"""The time series a study keeps when asked (``--keep-series``): one ``.npz`` per run.

A study keeps no series by default (each run's metrics are computed in a compiled pass
right after it). With ``--keep-series`` (``montecarlo``, ``sweep``;
``LocalBackend(series_dir=...)`` in Python) each finished run's series (``batch.SERIES``,
with a drive ``batch.DRIVE_SERIES``) are written, whole or not at all, to
``<study>/series/run_<index>.npz`` before its row joins ``results.csv``, so a row that a
run with the flag wrote has its series; a run that diverged has none.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._atomic import atomic_path
from ..errors import ResourceError
from .batch import DRIVE_SERIES, SERIES, Outcome
from .errors import StudyError

#: the folder of a study that holds the kept series
FOLDER = "series"


def series_path(folder: str | Path, index: int) -> Path:
    """Where run ``index``'s series are kept in the series folder ``folder``."""
    return Path(folder) / f"run_{int(index):06d}.npz"


def save_series(folder: Path, outcome: Outcome) -> Path | None:
    """Write ``outcome``'s series (None when it kept none, e.g. a run that diverged)."""
    if outcome.series is None:
        return None
    path = series_path(folder, outcome.index)
    arrays: dict[str, Any] = dict(outcome.series)
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, **arrays)
    return path


def load_series(study: str | Path, index: int) -> dict[str, NDArray[np.float64]]:
    """The series a study kept of run ``index``: arrays by name (SI units; ``t`` (N + 1,),
    the others (N + 1, 3)).

    Raises
    ------
    FileNotFoundError
        The study kept no series of that run (not run with ``--keep-series``, or the run
        diverged); the message says which.
    """
    path = series_path(Path(study) / FOLDER, index)
    if not path.is_file():
        raise FileNotFoundError(
            f"{path}: no series of run {index} (the study keeps series only with "
            "--keep-series, and none of a run that diverged)"
        )
    with np.load(path) as data:
        return {name: data[name] for name in data.files}


def refuse_kept_series(backend: object, study: str) -> None:
    """Refuse a backend that keeps series for a ``study`` whose runs share indices across
    its batches (``tune``'s evaluations, ``pareto``'s families): their files would overwrite
    each other.

    Raises
    ------
    StudyError
        ``backend`` keeps series.
    """
    if getattr(backend, "series_dir", None) is not None:
        raise StudyError(
            f"{study} does not keep series (its batches number their runs from 0 again, so "
            "the files would overwrite each other); keep them with montecarlo or sweep"
        )


def series_bytes(n_steps: int, drive: bool) -> int:
    """About what one run's ``.npz`` takes on the disk: ``t`` and the (N + 1, 3) series."""
    columns = 1 + 3 * (len(SERIES) - 1) + (3 * len(DRIVE_SERIES) if drive else 0)
    return 8 * (n_steps + 1) * columns + 4096


def check_disk(folder: Path, n_runs: int, bytes_per_run: int) -> None:
    """Refuse to keep ``n_runs`` runs' series in ``folder`` when the disk lacks the room.

    Raises
    ------
    ResourceError
        The estimate is over the free space of the disk that holds ``folder``.
    """
    folder.mkdir(parents=True, exist_ok=True)
    need = n_runs * bytes_per_run
    free = shutil.disk_usage(folder).free
    if need > free:
        raise ResourceError(
            f"--keep-series: {n_runs} runs' series need about {need / 1e9:.1f} GB, more than "
            f"the {free / 1e9:.1f} GB free on the disk of {folder}; keep fewer runs or "
            "shorter ones, or leave the series out"
        )
