"""The output folder of a command: checked before the work, cleared by ``--overwrite``.

Every file of a run is written whole or not at all (:func:`deltarobot.run_folder.atomic_path`);
this module makes the folder itself safe to write into (docs/guarantees.md):

- :func:`prepare_folder` checks, before a simulation starts, that the folder is (or can be
  made) a writable folder, and refuses one that already holds a run unless ``overwrite``,
  which first removes the files that earlier run wrote (:data:`RUN_FILES`,
  :data:`COMPARE_FILES`, never other files);
- :func:`write_failed` turns an ``OSError`` met while writing into an error that says
  which of the run's files were kept;
- :func:`sigterm_as_exit` makes SIGTERM unwind like Ctrl-C, so the temporaries of the
  writes in progress are removed.
"""

from __future__ import annotations

import contextlib
import signal
import tempfile
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path
from types import FrameType

from .. import run_folder
from ..errors import DeltaRobotError


class OutputError(DeltaRobotError, OSError):
    """The output folder cannot be used, holds a run already, or a write into it failed."""


#: the data files of a run (:meth:`SimulationResult.save`, ``deltarobot run``); the first
#: two mark a folder that holds a run
DATA_FILES = (
    run_folder.TIMESERIES_FILE,
    run_folder.METRICS_FILE,
    run_folder.ROBOT_FILE,
    run_folder.SCENARIO_FILE,
)
#: every file ``deltarobot run`` writes, and the default outputs of ``deltarobot animate``
RUN_FILES = (
    *DATA_FILES,
    "report.md",
    "report.html",
    "joint_tracking.png",
    "joint_errors.png",
    "torques.png",
    "paths.png",
    "xyz_errors.png",
    "sliding_variables.png",
    "adaptive_estimates.png",
    "drive_currents.png",
    "drive_backlash.png",
    "animation.mp4",
    "animation.gif",
    "snapshot.png",
)
#: the files ``deltarobot compare`` writes beside one data folder per controller
COMPARE_FILES = (
    "compare.md",
    "compare_joint_tracking.png",
    "compare_joint_errors.png",
    "compare_torques.png",
    "compare_paths.png",
    "compare_xyz_errors.png",
)
_MARKERS = (run_folder.TIMESERIES_FILE, run_folder.METRICS_FILE, "compare.md")


def _folders(folder: Path, subfolders: Iterable[str]) -> list[Path]:
    return [folder, *(folder / s for s in subfolders)]


def earlier_run(folder: str | Path, subfolders: Iterable[str] = ()) -> list[Path]:
    """The files in ``folder`` (and its ``subfolders``) that mark a run written there."""
    return [d / m for d in _folders(Path(folder), subfolders) for m in _MARKERS if (d / m).exists()]


def clear_run(folder: str | Path, subfolders: Iterable[str] = ()) -> list[Path]:
    """Remove what a run (or a comparison) wrote into ``folder``: the files named in
    :data:`RUN_FILES` and :data:`COMPARE_FILES`, their ``.part`` leftovers, and in each of
    ``subfolders`` the data files (and the folder, if that emptied it). Other files stay.

    Returns the files removed.
    """
    removed: list[Path] = []
    for d in _folders(Path(folder), subfolders):
        top = d == Path(folder)
        before = len(removed)
        for name in (*RUN_FILES, *COMPARE_FILES) if top else DATA_FILES:
            for path in (d / name, d / (name + run_folder.PART)):
                if path.is_file() or path.is_symlink():
                    path.unlink()
                    removed.append(path)
        if not top and len(removed) > before and not any(d.iterdir()):
            d.rmdir()
    return removed


def check_folder(folder: str | Path) -> Path | None:
    """Make ``folder`` a folder this process can write into, or raise :class:`OutputError`.

    Missing folders are created (with their parents); a probe file is written and
    removed. Returns the topmost folder created (``None`` if it existed), for
    :func:`remove_if_empty` after a failure.
    """
    path = Path(folder)
    if path.exists() and not path.is_dir():
        raise OutputError(f"output folder {path} is a file, not a folder")
    top = next((p for p in (path, *path.parents) if p.exists()), None)
    if top is not None and not top.is_dir():
        raise OutputError(f"cannot create output folder {path}: {top} is a file")
    created = next((p for p in (*reversed(path.parents), path) if not p.exists()), None)
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path, prefix=".deltarobot-probe-"):
            pass
    except OSError as exc:
        remove_if_empty(created, path)
        raise OutputError(f"output folder {path} is not writable: {exc.strerror or exc}") from None
    return created


def remove_if_empty(created: Path | None, folder: str | Path) -> None:
    """Remove ``folder`` and its parents up to ``created`` while they are empty."""
    if created is None:
        return
    for p in (Path(folder), *Path(folder).parents):
        with contextlib.suppress(OSError):
            p.rmdir()
        if p == created:
            return


def prepare_folder(
    folder: str | Path, *, overwrite: bool, subfolders: Iterable[str] = ()
) -> Path | None:
    """Check ``folder`` before the work starts (:func:`check_folder`); if it holds a run
    already, refuse unless ``overwrite``, which removes that run first (:func:`clear_run`).

    Returns what :func:`check_folder` returns.
    """
    path = Path(folder)
    subfolders = tuple(subfolders)
    if path.is_dir():
        found = earlier_run(path, subfolders)
        if found and not overwrite:
            names = ", ".join(str(p.relative_to(path)) for p in found)
            raise OutputError(
                f"{path} already holds a run ({names}); pass --overwrite to replace it "
                "(it removes the files that run wrote, nothing else) or choose another --out"
            )
        if found:
            clear_run(path, subfolders)
    return check_folder(path)


def write_failed(exc: OSError, folder: str | Path, subfolders: Iterable[str] = ()) -> OutputError:
    """The error to raise when writing into ``folder`` failed: what failed, what was kept."""
    path = Path(folder)
    kept = [
        str(d.relative_to(path) / n)
        for d in _folders(path, subfolders)
        for n in (*RUN_FILES, *COMPARE_FILES)
        if (d / n).is_file()
    ]
    return OutputError(
        f"writing into {path} failed ({exc.strerror or exc}"
        f"{f': {exc.filename}' if exc.filename else ''}); kept, each file whole: "
        f"{', '.join(kept) if kept else 'nothing'}"
    )


@contextlib.contextmanager
def sigterm_as_exit() -> Iterator[None]:
    """While the block runs, SIGTERM raises ``SystemExit(143)`` (as Ctrl-C raises
    ``KeyboardInterrupt``): the writes in progress remove their temporaries. The block ends
    in ``SystemExit(143)`` once SIGTERM came, also where a library it ran through turned the
    exit into an error of its own (that error is its ``__cause__``)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def handler(signum: int, frame: FrameType | None) -> None:
        received.append(signum)
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    except Exception as exc:
        if received:
            raise SystemExit(128 + received[0]) from exc
        raise
    finally:
        signal.signal(signal.SIGTERM, previous)
