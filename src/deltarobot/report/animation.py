"""Animations and snapshots of a simulation run: the robot drawn in up to four views.

A run directory holds ``timeseries.csv`` (a header row, then one row per sample with at
least the columns :data:`REQUIRED_COLUMNS`, in s, rad and m) and ``robot.json`` (the
fields of the :class:`~deltarobot.robot.DeltaRobot`, as ``dataclasses.asdict`` writes
them). :func:`animate_run` turns one into an mp4 or a gif, :func:`snapshot` into a PNG.

The views follow the thesis's Mechanics Explorer (Figs. 5.29-5.30): an isometric 3-D
view, front (XZ), side (YZ) and top (XY). Each shows the base triangle, the three upper
arms, each forearm parallelogram (two rods ``robot.rod_spacing`` apart along the hinge
axis), the platform triangle, the whole desired path and the actual path traced so far.

Rendering is headless: a bare :class:`matplotlib.figure.Figure` on the Agg canvas (no
pyplot, no display). The figure and its artists are built once; each frame only updates
their data and redraws the moving artists over a saved background (blitting). mp4 needs
the optional extra ``video`` (imageio with imageio-ffmpeg, whose wheel ships ffmpeg);
gif and PNG need only matplotlib and Pillow.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import ArrayLike, NDArray

from .._kinematics_kernels import COS_PHI, SIN_PHI
from ..errors import MissingExtraError, ScenarioError
from ..kinematics import as_vectors, forward_kinematics
from ..robot import DeltaRobot

FloatArray = NDArray[np.float64]

TIMESERIES_FILE = "timeseries.csv"
ROBOT_FILE = "robot.json"
#: columns ``timeseries.csv`` must have (others are ignored): s, rad, m
REQUIRED_COLUMNS = (
    "t",
    *("q1", "q2", "q3", "q1_ref", "q2_ref", "q3_ref"),
    *("x", "y", "z", "x_ref", "y_ref", "z_ref"),
)
FORMATS = ("mp4", "gif")
VIEW_COUNTS = (1, 2, 4)
VIDEO_EXTRA = "pip install 'deltarobot[video]'"

#: unit vectors per leg (rows): along the actuated joint and elbow hinge axes, and
#: outward from the centre in the leg's plane (leg 1: +x and -y)
HINGE_AXES = np.stack([COS_PHI, SIN_PHI, np.zeros(3)], axis=1)
RADIAL_AXES = np.stack([SIN_PHI, -COS_PHI, np.zeros(3)], axis=1)
_EZ = np.array([0.0, 0.0, 1.0])

_LAYOUTS = {1: ("iso",), 2: ("iso", "top"), 4: ("iso", "front", "side", "top")}
_PLANES = {"front": (0, 2), "side": (1, 2), "top": (0, 1)}
_TITLES = {
    "iso": "3-D (isometric)",
    "front": "front (XZ)",
    "side": "side (YZ)",
    "top": "top (XY)",
}
_PIXELS = {1: (768, 800), 2: (1280, 672), 4: (1024, 960)}  # at dpi 100; multiples of 16
_MAX_TRACE = 4000  # points of the traced path kept for drawing
_STYLE: dict[str, dict[str, Any]] = {
    "base": {"color": "0.25", "lw": 3.0, "solid_capstyle": "round"},
    "arms": {"color": "tab:blue", "lw": 3.0, "marker": "o", "ms": 4.0},
    "forearms": {"color": "tab:orange", "lw": 1.3},
    "platform": {"color": "tab:green", "lw": 2.5},
    # wide and pale under the thin actual path, so both show where they overlap
    "ref": {"color": "0.45", "lw": 3.5, "ls": (0, (3, 1.5)), "alpha": 0.5},
    "trace": {"color": "tab:red", "lw": 1.5},
    "tcp": {"color": "tab:red", "marker": "o", "ms": 4.0, "ls": "none"},
}


# --- geometry ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Skeleton:
    """The points drawn for the robot, in the base frame [m].

    Attributes
    ----------
    base : ndarray, shape (4, 3)
        Base triangle, closed (first vertex repeated).
    joints : ndarray, shape (3, 3)
        Actuated joints, one row per leg (midpoints of the base triangle's sides).
    elbows : ndarray, shape (..., 3, 3)
        Elbows, ``rf`` from the joints.
    attachments : ndarray, shape (..., 3, 3)
        Forearm attachments on the platform (midpoints of its sides).
    rods : ndarray, shape (..., 3, 2, 2, 3)
        Forearm rods: leg, rod (``-`` then ``+`` along the hinge axis), end (elbow end,
        platform end), xyz. Each rod is ``re`` long; the two of a leg are
        ``rod_spacing`` apart.
    platform : ndarray, shape (..., 4, 3)
        Platform triangle, closed.
    """

    base: FloatArray
    joints: FloatArray
    elbows: FloatArray
    attachments: FloatArray
    rods: FloatArray
    platform: FloatArray

    def arm_polyline(self) -> FloatArray:
        """Upper arms as one polyline with NaN breaks, shape (..., 8, 3) [m]."""
        lead = self.elbows.shape[:-2]
        pts = np.full((*lead, 3, 3, 3), np.nan)
        pts[..., 0, :] = np.broadcast_to(self.joints, self.elbows.shape)
        pts[..., 1, :] = self.elbows
        return pts.reshape(*lead, 9, 3)[..., :-1, :]

    def forearm_polyline(self) -> FloatArray:
        """Forearm parallelograms as one polyline with NaN breaks, shape (..., 17, 3) [m]."""
        lead = self.rods.shape[:-4]
        r = self.rods
        pts = np.full((*lead, 3, 6, 3), np.nan)
        pts[..., 0, :] = r[..., 0, 0, :]
        pts[..., 1, :] = r[..., 1, 0, :]
        pts[..., 2, :] = r[..., 1, 1, :]
        pts[..., 3, :] = r[..., 0, 1, :]
        pts[..., 4, :] = r[..., 0, 0, :]
        return pts.reshape(*lead, 18, 3)[..., :-1, :]


def _triangle(centre: FloatArray, radius: float, side: float) -> FloatArray:
    """Closed equilateral triangle whose sides touch ``centre + radius * RADIAL_AXES``."""
    mid = centre[..., None, :] + radius * RADIAL_AXES
    verts = mid + 0.5 * side * HINGE_AXES
    return np.concatenate([verts, verts[..., :1, :]], axis=-2)


def skeleton(robot: DeltaRobot, q: ArrayLike, p: ArrayLike | None = None) -> Skeleton:
    """The segments that draw ``robot`` at joint angles ``q``.

    Parameters
    ----------
    robot : DeltaRobot
    q : array_like, shape (..., 3)
        Joint angles [rad].
    p : array_like, shape (..., 3), optional
        Platform centre [m]. Default: the forward kinematics of ``q``. When given, it is
        drawn as given, so a plant whose ``p`` disagrees with ``q`` shows it.

    Returns
    -------
    Skeleton

    Raises
    ------
    ValueError
        ``q`` or ``p`` has the wrong shape, or is not finite.
    UnreachableError, SingularityError
        ``p`` is omitted and the forward kinematics of ``q`` fails.
    """
    qa = as_vectors(q, "q", "rad")
    if p is None:
        pa = forward_kinematics(robot, qa)
    else:
        pa = as_vectors(p, "p", "m")
        if pa.shape != qa.shape:
            raise ValueError(f"p must have the shape of q {qa.shape} [m], got {pa.shape}")
    big_r, r = robot.base_radius, robot.platform_radius
    joints = big_r * RADIAL_AXES
    cos_q = np.cos(qa)[..., None]
    sin_q = np.sin(qa)[..., None]
    elbows = joints + robot.rf * (cos_q * RADIAL_AXES - sin_q * _EZ)
    attachments = pa[..., None, :] + r * RADIAL_AXES
    half = 0.5 * float(robot.rod_spacing or 0.0) * HINGE_AXES
    rods = np.empty((*qa.shape[:-1], 3, 2, 2, 3))
    rods[..., 0, 0, :] = elbows - half
    rods[..., 0, 1, :] = attachments - half
    rods[..., 1, 0, :] = elbows + half
    rods[..., 1, 1, :] = attachments + half
    return Skeleton(
        base=_triangle(np.zeros(3), big_r, robot.f),
        joints=joints,
        elbows=elbows,
        attachments=attachments,
        rods=rods,
        platform=_triangle(pa, r, robot.e),
    )


# --- run directory ----------------------------------------------------------------------


@dataclass(frozen=True)
class RunData:
    """What a run directory holds, as arrays.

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


def load_robot(path: str | Path) -> DeltaRobot:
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
    if not path.is_file():
        raise ScenarioError(f"run directory {path.parent}: missing file {path.name}")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ScenarioError(f"{path}: not readable as JSON: {exc}") from None
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: expected a JSON object of DeltaRobot fields")
    known = {f.name: f for f in fields(DeltaRobot)}
    extra = sorted(set(data) - set(known))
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
    except TypeError as exc:  # a required field is missing
        raise ScenarioError(f"{path}: {exc}") from None
    except ValueError as exc:
        raise ScenarioError(f"{path}: {exc}") from None


def _read_table(path: Path) -> tuple[list[str], FloatArray]:
    if not path.is_file():
        raise ScenarioError(f"run directory {path.parent}: missing file {path.name}")
    with path.open(encoding="utf-8") as fh:
        header = ""
        n_skip = 0
        for line in fh:
            n_skip += 1
            if line.strip() and not line.lstrip().startswith("#"):
                header = line
                break
    names = [h.strip() for h in header.strip().split(",")]
    if not header:
        raise ScenarioError(f"{path}: empty file, expected a header row")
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
    return names, table


def load_run(run_dir: str | Path) -> RunData:
    """Read a run directory (``timeseries.csv`` and ``robot.json``).

    Rows from the first one with a NaN or infinite value in a required column on are
    dropped with a warning (a diverged run is shown up to where it diverged).

    Parameters
    ----------
    run_dir : str or Path

    Returns
    -------
    RunData

    Raises
    ------
    ScenarioError
        The directory or a file is missing, a required column is missing (the message
        names it), the table is not numeric, time decreases, or the first row is not
        finite.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ScenarioError(f"run directory {run_dir} does not exist")
    csv_path = run_dir / TIMESERIES_FILE
    names, table = _read_table(csv_path)
    missing = [c for c in REQUIRED_COLUMNS if c not in names]
    if missing:
        raise ScenarioError(
            f"{csv_path}: missing column(s) {', '.join(missing)}; "
            f"required: {', '.join(REQUIRED_COLUMNS)}"
        )
    cols = {c: table[:, names.index(c)] for c in REQUIRED_COLUMNS}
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

    def vec(*keys: str) -> FloatArray:
        return np.stack([cols[k] for k in keys], axis=1)

    return RunData(
        robot=load_robot(run_dir / ROBOT_FILE),
        t=t.copy(),
        q=vec("q1", "q2", "q3"),
        q_ref=vec("q1_ref", "q2_ref", "q3_ref"),
        p=vec("x", "y", "z"),
        p_ref=vec("x_ref", "y_ref", "z_ref"),
    )


# --- frames -----------------------------------------------------------------------------


def frame_times(t: ArrayLike, fps: float = 25.0, speed: float = 1.0) -> FloatArray:
    """Simulation times [s] of the frames: ``speed`` simulated seconds per second of video.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], non-decreasing.
    fps : float
        Frames per second of video, > 0.
    speed : float
        Playback speed, > 0 (2 plays twice as fast as real time).

    Returns
    -------
    ndarray, shape (M,)
        ``t[0] + k speed / fps`` for ``k = 0 .. floor(duration fps / speed)``.

    Raises
    ------
    ScenarioError
        ``fps`` or ``speed`` is not finite and positive, or ``t`` is empty.
    """
    ta = np.asarray(t, dtype=float).reshape(-1)
    _check_rate(fps, speed)
    if ta.size == 0:
        raise ScenarioError("t is empty: need at least one sample")
    duration = float(ta[-1] - ta[0])
    n = math.floor(duration * fps / speed + 1e-9) + 1
    return ta[0] + np.arange(n) * (speed / fps)


def _check_rate(fps: float, speed: float) -> None:
    for name, value in (("fps", fps), ("speed", speed)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ScenarioError(f"{name} must be a finite number > 0, got {value!r}")


def _check_views(views: int) -> None:
    if views not in VIEW_COUNTS:
        raise ScenarioError(f"views must be one of {VIEW_COUNTS}, got {views!r}")


class _Scene:
    """One figure with its artists, built once; :meth:`show` moves them to a frame."""

    def __init__(
        self,
        robot: DeltaRobot,
        t: FloatArray,
        q: FloatArray,
        p: FloatArray,
        p_ref: FloatArray,
        views: int,
        dpi: float,
        animated: bool,
    ) -> None:
        self.robot, self.t, self.q, self.p = robot, t, q, p
        self.animated = animated
        stride = max(1, math.ceil(t.size / _MAX_TRACE))
        self.trace_idx = np.arange(0, t.size, stride)
        shown = skeleton(robot, q[self.trace_idx], p[self.trace_idx])
        w0, h0 = _PIXELS[views]
        w = max(16, 16 * round(w0 * dpi / 100.0 / 16))
        h = max(16, 16 * round(h0 * dpi / 100.0 / 16))
        # +0.25 px: Agg truncates width * dpi to an integer
        self.fig = Figure(figsize=((w + 0.25) / dpi, (h + 0.25) / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        lo, hi = _bounds(shown, p, p_ref)
        self.dynamic: list[tuple[Any, list[Any]]] = []
        self.lines: list[tuple[str, Any, tuple[int, ...]]] = []
        rows, cols = (2, 2) if views == 4 else (1, views)
        bottom = 0.12 if views == 4 else 0.16 if views == 2 else 0.13
        grid = self.fig.add_gridspec(
            rows,
            cols,
            left=0.07,
            right=0.98,
            top=0.91 if views > 1 else 0.87,
            bottom=bottom,
            wspace=0.25,
            hspace=0.3,
        )
        for k, view in enumerate(_LAYOUTS[views]):
            self._add_view(grid[k // cols, k % cols], view, lo, hi, shown, p_ref)
        self.text = self.fig.text(
            0.5, 0.955, "", ha="center", va="center", fontsize=13, animated=animated
        )
        handles = [
            Line2D([], [], label="desired path", **_STYLE["ref"]),
            Line2D([], [], label="actual path", **_STYLE["trace"]),
            Line2D([], [], label="base", **_STYLE["base"]),
            Line2D([], [], label="upper arms", **_STYLE["arms"]),
            Line2D([], [], label="forearms", **_STYLE["forearms"]),
            Line2D([], [], label="platform", **_STYLE["platform"]),
        ]
        self.fig.legend(
            handles=handles, loc="lower center", ncol=6 if views > 1 else 3, frameon=False
        )
        self.background: Any = None

    def _add_view(
        self, cell: Any, view: str, lo: FloatArray, hi: FloatArray, sk: Skeleton, ref: Any
    ) -> None:
        if view == "iso":
            ax = self.fig.add_subplot(cell, projection="3d", proj_type="ortho")
            ax.view_init(elev=math.degrees(math.atan(1 / math.sqrt(2))), azim=-45.0)
            ax.set_zlim(lo[2], hi[2])
            ax.set_box_aspect(tuple(hi - lo), zoom=1.1)  # equal scales on x, y, z
            ax.set_zlabel("z [m]")
            dims: tuple[int, ...] = (0, 1, 2)
        else:
            ax = self.fig.add_subplot(cell)
            ax.set_aspect("equal", adjustable="box")
            ax.grid(True, lw=0.4, alpha=0.5)
            dims = _PLANES[view]
        i, j = dims[:2]
        ax.set_xlim(lo[i], hi[i])
        ax.set_ylim(lo[j], hi[j])
        ax.set_autoscale_on(False)
        ax.set_xlabel(f"{'xyz'[i]} [m]")
        ax.set_ylabel(f"{'xyz'[j]} [m]")
        ax.set_title(_TITLES[view])
        ax.plot(*sk.base[:, dims].T, **_STYLE["base"])
        ax.plot(*ref[:, dims].T, **_STYLE["ref"])
        moving = []
        for key in ("forearms", "arms", "platform", "trace", "tcp"):
            (line,) = ax.plot(*[[]] * len(dims), animated=self.animated, **_STYLE[key])
            self.lines.append((key, line, dims))
            moving.append(line)
        self.dynamic.append((ax, moving))

    def show(self, sample: int, time: float) -> None:
        """Move the artists to the state of sample ``sample``, labelled ``time`` [s]."""
        m = int(np.searchsorted(self.trace_idx, sample, side="right"))
        trace = self.p[self.trace_idx[:m]]
        if self.trace_idx[m - 1] != sample:
            trace = np.concatenate([trace, self.p[sample : sample + 1]])
        sk = skeleton(self.robot, self.q[sample], self.p[sample])
        data = {
            "forearms": sk.forearm_polyline(),
            "arms": sk.arm_polyline(),
            "platform": sk.platform,
            "trace": trace,
            "tcp": self.p[sample : sample + 1],
        }
        for key, line, dims in self.lines:
            pts = data[key]
            if len(dims) == 3:
                line.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
            else:
                line.set_data(pts[:, dims[0]], pts[:, dims[1]])
        self.text.set_text(f"{self.robot.name}    t = {time:7.3f} s")

    def grab(self) -> NDArray[np.uint8]:
        """The figure as an RGB image, shape (H, W, 3)."""
        if not self.animated:
            self.canvas.draw()
        else:
            if self.background is None:
                self.canvas.draw()
                self.background = self.canvas.copy_from_bbox(self.fig.bbox)
            self.canvas.restore_region(self.background)
            for ax, artists in self.dynamic:
                for artist in artists:
                    ax.draw_artist(artist)
            self.fig.draw_artist(self.text)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def _bounds(sk: Skeleton, p: FloatArray, p_ref: FloatArray) -> tuple[FloatArray, FloatArray]:
    pts = np.concatenate(
        [
            sk.base,
            sk.rods.reshape(-1, 3),
            sk.elbows.reshape(-1, 3),
            sk.platform.reshape(-1, 3),
            p,
            p_ref,
        ]
    )
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.06 * float((hi - lo).max())
    return lo - pad, hi + pad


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


def _samples(t: FloatArray, times: FloatArray) -> NDArray[np.intp]:
    """Index of the last sample at or before each time (the state shown)."""
    tol = 1e-9 * max(1.0, float(np.abs(t).max()))
    idx = np.searchsorted(t, times + tol, side="right") - 1
    return np.clip(idx, 0, t.size - 1)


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
        Frames per second of video, > 0.
    speed : float
        Simulated seconds per second of video, > 0.
    dpi : float
        Resolution; 100 gives 1024 x 960 px for 4 views, 1280 x 672 for 2,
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
        or ``dpi`` not positive (raised at the call, before any frame).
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
) -> tuple[_Scene, NDArray[np.intp], FloatArray]:
    ta, qa, pa, ra = _check_series(t, q, p, p_ref)
    _check_views(views)
    _check_rate(fps, speed)
    _check_dpi(dpi)
    times = frame_times(ta, fps, speed)
    scene = _Scene(robot, ta, qa, pa, ra, views, dpi, animated=animated)
    return scene, _samples(ta, times), times


def _check_dpi(dpi: float) -> None:
    if not (isinstance(dpi, int | float) and math.isfinite(dpi) and dpi > 0):
        raise ScenarioError(f"dpi must be a finite number > 0, got {dpi!r}")


def _frames(
    scene: _Scene, idx: NDArray[np.intp], times: FloatArray, progress: bool
) -> Iterator[NDArray[np.uint8]]:
    from tqdm.auto import tqdm

    for k in tqdm(range(times.size), desc="animate", unit="frame", disable=not progress):
        scene.show(int(idx[k]), float(times[k]))
        yield scene.grab()


# --- files ------------------------------------------------------------------------------


def _resolve_format(fmt: str | None, out: str | Path | None) -> str:
    suffix = Path(out).suffix.lower().lstrip(".") if out is not None else ""
    if fmt is None:
        fmt = suffix if suffix in FORMATS else "mp4"
    fmt = fmt.lower()
    if fmt not in FORMATS:
        raise ScenarioError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if suffix and suffix != fmt:
        raise ScenarioError(f"output file {out} does not end in .{fmt} (format {fmt})")
    return fmt


class _Mp4Writer:
    def __init__(self, out: Path, fps: float) -> None:
        try:
            import imageio.v2 as iio
            import imageio_ffmpeg  # noqa: F401  (ships the ffmpeg binary)
        except ImportError as exc:
            raise MissingExtraError(
                f"writing mp4 needs imageio and imageio-ffmpeg ({exc.name} is missing): "
                f"{VIDEO_EXTRA}"
            ) from None
        self._writer = iio.get_writer(
            out,
            format="FFMPEG",
            mode="I",
            fps=fps,
            codec="libx264",
            pixelformat="yuv420p",
            quality=7,
            macro_block_size=16,
            ffmpeg_log_level="error",
            # 2.5x less encoding time than the default "medium", same file size here
            output_params=["-preset", "veryfast"],
        )

    def add(self, frame: NDArray[np.uint8]) -> None:
        self._writer.append_data(frame)

    def close(self) -> None:
        self._writer.close()


class _GifWriter:
    """Streams a looping GIF: one global palette, each frame cropped to what changed.

    Pillow's own multi-frame save keeps every frame until the end; this writes them as
    they come (Pillow's ``GifImagePlugin.getdata`` encodes each frame's LZW data).
    """

    def __init__(self, out: Path, fps: float) -> None:
        from PIL import GifImagePlugin, Image

        self._image = Image
        self._getdata = GifImagePlugin.getdata
        self.out = out
        self.duration = max(20, round(100.0 / fps) * 10)  # GIF delays are in 1/100 s
        self.palette: Any = None
        self.previous: NDArray[np.uint8] | None = None
        self.fh: Any = None

    def set_palette(self, frame: NDArray[np.uint8]) -> None:
        img = self._image.fromarray(frame)
        self.palette = img.quantize(256, method=self._image.Quantize.FASTOCTREE)

    def add(self, frame: NDArray[np.uint8]) -> None:
        if self.palette is None:
            self.set_palette(frame)
        img = self._image.fromarray(frame).quantize(
            palette=self.palette, dither=self._image.Dither.NONE
        )
        index = np.asarray(img)
        if self.fh is None:
            self.fh = self.out.open("wb")
            colours = bytes(self.palette.getpalette()[: 3 * 256]).ljust(768, b"\0")
            h, w = index.shape
            self.fh.write(b"GIF89a" + _u16(w) + _u16(h) + bytes([0xF7, 0, 0]) + colours)
            self.fh.write(b"!\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")  # loop forever
            box = (0, 0, w, h)
        else:
            changed = index != self.previous
            rows = np.flatnonzero(changed.any(axis=1))
            cols = np.flatnonzero(changed.any(axis=0))
            if rows.size == 0:  # unchanged: one pixel keeps the frame's delay
                rows = cols = np.zeros(1, dtype=np.intp)
            box = (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)
        self.previous = index
        part = img.crop(box) if box != (0, 0, *index.shape[::-1]) else img
        for chunk in self._getdata(part, offset=box[:2], duration=self.duration):
            self.fh.write(chunk)

    def close(self) -> None:
        if self.fh is not None:
            self.fh.write(b";")
            self.fh.close()
            self.fh = None


def _u16(value: int) -> bytes:
    return int(value).to_bytes(2, "little")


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
    fmt = _resolve_format(fmt, out)
    run = load_run(run_dir)
    scene, idx, times = _plan(
        run.robot, run.t, run.q, run.p, run.p_ref, views, fps, speed, dpi, animated=True
    )
    path = Path(run_dir) / f"animation.{fmt}" if out is None else Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    writer: _Mp4Writer | _GifWriter
    if fmt == "mp4":
        writer = _Mp4Writer(path, fps)
    else:
        writer = _GifWriter(path, fps)
        # one palette for all frames, from the busiest: the last, with the whole path
        scene.show(int(idx[-1]), float(times[-1]))
        writer.set_palette(scene.grab())
    try:
        for frame in _frames(scene, idx, times, progress):
            writer.add(frame)
        writer.close()
    except BaseException:
        writer.close()
        path.unlink(missing_ok=True)
        raise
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
    run = load_run(run_dir)
    _check_views(views)
    _check_dpi(dpi)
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
    scene.show(int(_samples(run.t, np.array([float(time)]))[0]), float(time))
    path.parent.mkdir(parents=True, exist_ok=True)
    scene.fig.savefig(path, dpi=dpi)
    return path
