"""Animations and snapshots of a simulation run: the robot drawn in up to four views.

A run directory holds ``timeseries.csv`` (a header row, then one row per sample with at
least the columns :data:`REQUIRED_COLUMNS`, in s, rad and m) and ``robot.json`` (the
fields of the :class:`~deltarobot.robot.DeltaRobot`); :mod:`deltarobot.run_folder` reads
them. :func:`animate_run` turns one into an mp4 or a gif, :func:`snapshot` into a PNG,
:func:`render_frames` yields the frames as images.

The views follow the thesis's Mechanics Explorer (Figs. 5.29-5.30): an isometric 3-D
view, front (XZ), side (YZ) and top (XY). Each shows the base triangle, the three upper
arms, each forearm parallelogram (two rods ``robot.rod_spacing`` apart along the hinge
axis), the platform triangle, the whole desired path and the actual path traced so far.

Rendering is headless: a bare :class:`matplotlib.figure.Figure` on the Agg canvas (no
pyplot, no display). The figure and its artists are built once; each frame only updates
their data and redraws the moving artists over a saved background (blitting). mp4 and
gif need the optional extra ``video`` (imageio with imageio-ffmpeg, whose wheel ships
ffmpeg); PNG needs only matplotlib.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from numpy.typing import ArrayLike, NDArray

from .. import run_folder
from ..errors import ScenarioError
from ..kinematics import as_vectors
from ..robot import DeltaRobot
from .frame_timing import check_rate, frame_times, sample_indices
from .scene import Scene, check_dpi, check_views
from .video import open_writer, resolve_format

FloatArray = NDArray[np.float64]

_SHOWN = ("q", "q_ref", "p", "p_ref")  # the series an animation draws
_COLUMNS = {name: cols for name, cols in run_folder.SERIES if name in _SHOWN}
#: columns ``timeseries.csv`` must have for an animation (others are ignored): s, rad, m
REQUIRED_COLUMNS = ("t", *(c for name in _SHOWN for c in _COLUMNS[name]))


# --- what an animation reads from a run directory -----------------------------------------


@dataclass(frozen=True)
class RunData:
    """What an animation needs from a run directory, as arrays.

    Attributes
    ----------
    robot : DeltaRobot
    t : ndarray, shape (N,)
        Time [s], non-decreasing.
    q, q_ref : ndarray, shape (N, 3)
        Joint angles and their reference [rad].
    p, p_ref : ndarray, shape (N, 3)
        Platform centre and its reference [m].
    """

    robot: DeltaRobot
    t: FloatArray
    q: FloatArray
    q_ref: FloatArray
    p: FloatArray
    p_ref: FloatArray


def load_run_data(run_dir: str | Path) -> RunData:
    """Read what an animation needs from a run directory (``timeseries.csv``, ``robot.json``).

    The files are read by :mod:`deltarobot.run_folder`; only :data:`REQUIRED_COLUMNS`
    are needed (a whole run folder reads back with :func:`deltarobot.load_run`). Rows
    from the first one with a NaN or infinite value in a required column on are dropped
    with a warning (a diverged run is shown up to where it diverged).

    Raises
    ------
    ScenarioError
        The directory or a file is missing, a required column is missing (the message
        names it), the table is not numeric, time decreases, or the first row is not
        finite.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        what = "is a file, not a run folder" if run_dir.exists() else "does not exist"
        raise ScenarioError(f"run directory {run_dir} {what}")
    csv_path = run_dir / run_folder.TIMESERIES_FILE
    table = run_folder.read_table(csv_path)
    run_folder.require_columns(csv_path, table, REQUIRED_COLUMNS)
    cols = {c: table[c] for c in REQUIRED_COLUMNS}
    bad = ~np.isfinite(np.stack(list(cols.values()), axis=1)).all(axis=1)
    if bad.any():
        first = int(np.argmax(bad))
        if first == 0:
            raise ScenarioError(f"{csv_path}: the first data row has NaN or inf values")
        warnings.warn(
            f"{csv_path}: non-finite values from data row {first + 1} on; "
            f"showing the first {first} rows",
            stacklevel=2,
        )
        cols = {c: v[:first] for c, v in cols.items()}
    t = cols["t"]
    dec = np.flatnonzero(np.diff(t) < 0)
    if dec.size:
        raise ScenarioError(
            f"{csv_path}: column t decreases at data row {int(dec[0]) + 2} "
            f"({t[dec[0]]} -> {t[dec[0] + 1]} s)"
        )

    def vec(name: str) -> FloatArray:
        return np.stack([cols[k] for k in _COLUMNS[name]], axis=1)

    robot = run_folder.read_robot(run_dir / run_folder.ROBOT_FILE)
    return RunData(robot, t.copy(), vec("q"), vec("q_ref"), vec("p"), vec("p_ref"))


# --- frames -----------------------------------------------------------------------------


def _check_series(
    t: ArrayLike, q: ArrayLike, p: ArrayLike, p_ref: ArrayLike
) -> tuple[FloatArray, ...]:
    ta = np.asarray(t, dtype=float)
    if ta.ndim != 1 or ta.size == 0 or not np.isfinite(ta).all():
        raise ScenarioError(f"t must be a finite 1-D array of times [s], got shape {ta.shape}")
    if np.any(np.diff(ta) < 0):
        raise ScenarioError("t must be non-decreasing [s]")
    out = [ta]
    for name, value, unit in (("q", q, "rad"), ("p", p, "m"), ("p_ref", p_ref, "m")):
        try:
            arr = as_vectors(value, name, unit)
        except ValueError as exc:
            raise ScenarioError(str(exc)) from None
        if arr.shape != (ta.size, 3):
            raise ScenarioError(f"{name} must have shape ({ta.size}, 3) [{unit}], got {arr.shape}")
        out.append(arr)
    return tuple(out)


def render_frames(
    robot: DeltaRobot,
    t: ArrayLike,
    q: ArrayLike,
    p: ArrayLike,
    p_ref: ArrayLike,
    *,
    views: int = 4,
    fps: float = 25.0,
    speed: float = 1.0,
    dpi: float = 100.0,
    progress: bool = False,
) -> Iterator[NDArray[np.uint8]]:
    """Frames of the animation, as RGB images.

    Each frame shows the last sample at or before its time (see :func:`frame_times`),
    the whole desired path and the actual path up to that sample. The robot is drawn
    from ``q`` and ``p`` as given (see :func:`skeleton`).

    Parameters
    ----------
    robot : DeltaRobot
    t : array_like, shape (N,)
        Sample times [s], non-decreasing.
    q : array_like, shape (N, 3)
        Joint angles [rad].
    p, p_ref : array_like, shape (N, 3)
        Actual and desired platform centre [m].
    views : {1, 2, 4}
        1: isometric 3-D; 2: 3-D and top; 4: 3-D, front (XZ), side (YZ), top (XY).
    fps : float
        Frames per second of video, 1 to 240.
    speed : float
        Simulated seconds per second of video, 0.01 to 100.
    dpi : float
        Resolution, 30 to 600; 100 gives 1024 x 960 px for 4 views, 1280 x 672 for 2,
        768 x 800 for 1 (always multiples of 16).
    progress : bool
        Show a tqdm progress bar over the frames (on stderr).

    Yields
    ------
    ndarray, shape (H, W, 3), uint8

    Raises
    ------
    ScenarioError
        Bad shapes or non-finite values, ``views`` not in (1, 2, 4), ``fps``, ``speed``
        or ``dpi`` not finite or out of range (raised at the call, before any frame).
    """
    scene, idx, times = _plan(robot, t, q, p, p_ref, views, fps, speed, dpi, animated=True)
    return _frames(scene, idx, times, progress)


def _plan(
    robot: DeltaRobot,
    t: ArrayLike,
    q: ArrayLike,
    p: ArrayLike,
    p_ref: ArrayLike,
    views: int,
    fps: float,
    speed: float,
    dpi: float,
    animated: bool,
) -> tuple[Scene, NDArray[np.intp], FloatArray]:
    ta, qa, pa, ra = _check_series(t, q, p, p_ref)
    check_views(views)
    check_rate(fps, speed)
    check_dpi(dpi)
    times = frame_times(ta, fps, speed)
    scene = Scene(robot, ta, qa, pa, ra, views, dpi, animated=animated)
    return scene, sample_indices(ta, times), times


def _frames(
    scene: Scene, idx: NDArray[np.intp], times: FloatArray, progress: bool
) -> Iterator[NDArray[np.uint8]]:
    from tqdm.auto import tqdm

    for k in tqdm(range(times.size), desc="animate", unit="frame", disable=not progress):
        scene.show(int(idx[k]), float(times[k]))
        yield scene.grab()


# --- files ------------------------------------------------------------------------------


def animate_run(
    run_dir: str | Path,
    out: str | Path | None = None,
    fmt: str | None = None,
    views: int = 4,
    fps: float = 25.0,
    speed: float = 1.0,
    *,
    dpi: float = 100.0,
    progress: bool = True,
) -> Path:
    """Render a run directory to an mp4 or gif.

    Parameters
    ----------
    run_dir : str or Path
        Directory with ``timeseries.csv`` and ``robot.json``.
    out : str or Path, optional
        Output file; default ``run_dir/animation.<fmt>``. Its folder is created.
    fmt : {"mp4", "gif"}, optional
        Default: from the suffix of ``out``, else ``"mp4"``.
    views : {1, 2, 4}
    fps : float
        Frames per second of video (the run is sampled at these instants).
    speed : float
        Simulated seconds per second of video.
    dpi : float
        Resolution, see :func:`render_frames`.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ScenarioError
        The run directory is incomplete or malformed, or a parameter is bad; ``fmt``
        disagrees with the suffix of ``out``.
    MissingExtraError
        mp4 without the ``video`` extra (imageio, imageio-ffmpeg).
    """
    fmt = resolve_format(fmt, out)
    run = load_run_data(run_dir)
    scene, idx, times = _plan(
        run.robot, run.t, run.q, run.p, run.p_ref, views, fps, speed, dpi, animated=True
    )
    path = Path(run_dir) / f"animation.{fmt}" if out is None else Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    # written as <name>.part and renamed once whole: an interrupted or killed render never
    # leaves a shorter video under the final name (a leftover .part is overwritten next time)
    with run_folder.atomic_path(path) as tmp:
        writer = open_writer(fmt, tmp, fps)
        try:
            for frame in _frames(scene, idx, times, progress):
                writer.add(frame)
        finally:
            writer.close()
    return path


def snapshot(
    run_dir: str | Path,
    time: float,
    out: str | Path,
    views: int = 4,
    *,
    dpi: float = 100.0,
) -> Path:
    """Save the robot at simulated time ``time`` as an image (PNG, or any Matplotlib format).

    Parameters
    ----------
    run_dir : str or Path
        Directory with ``timeseries.csv`` and ``robot.json``.
    time : float
        Simulated time [s] within the run; the last sample at or before it is shown.
    out : str or Path
        Output file; the suffix chooses the format (``.png``, ``.pdf``, ``.svg``...).
    views : {1, 2, 4}
    dpi : float

    Returns
    -------
    Path

    Raises
    ------
    ScenarioError
        The run directory is incomplete or malformed, ``time`` is outside the run, or
        ``views`` or ``dpi`` is bad.
    """
    run = load_run_data(run_dir)
    check_views(views)
    check_dpi(dpi)
    t0, t1 = float(run.t[0]), float(run.t[-1])
    tol = 1e-9 * max(1.0, abs(t1))
    if not (isinstance(time, int | float) and t0 - tol <= time <= t1 + tol):
        raise ScenarioError(f"time must lie in the run, {t0} to {t1} s, got {time!r}")
    scene, _, _ = _plan(
        run.robot, run.t, run.q, run.p, run.p_ref, views, 1.0, 1.0, dpi, animated=False
    )
    path = Path(out)
    kinds = FigureCanvasAgg.get_supported_filetypes()
    if path.suffix.lower().lstrip(".") not in kinds:
        raise ScenarioError(
            f"snapshot file {path} must end in one of .{', .'.join(sorted(kinds))} (e.g. .png)"
        )
    scene.show(int(sample_indices(run.t, np.array([float(time)]))[0]), float(time))
    path.parent.mkdir(parents=True, exist_ok=True)
    run_folder.save_figure(scene.fig, path, dpi=dpi)
    return path
