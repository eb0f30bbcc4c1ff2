"""The Matplotlib scene of an animation: one figure of 1, 2 or 4 views, built once.

The views follow the thesis's Mechanics Explorer (Figs. 5.29-5.30): an isometric 3-D
view, front (XZ), side (YZ) and top (XY). Each shows the base triangle, the three upper
arms, each forearm parallelogram, the platform triangle, the whole desired path and the
actual path traced so far. Rendering is headless: a bare
:class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot, no display). Each frame
only updates the artists' data and, when animated, redraws the moving artists over a
saved background (blitting).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import NDArray

from .._validate import real
from ..errors import ScenarioError
from ..robot import DeltaRobot
from .skeleton import Skeleton, skeleton

FloatArray = NDArray[np.float64]

VIEW_COUNTS = (1, 2, 4)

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


def check_views(views: int) -> None:
    """Raise :class:`ScenarioError` unless ``views`` is one of :data:`VIEW_COUNTS`."""
    if views not in VIEW_COUNTS:
        raise ScenarioError(f"views must be one of {VIEW_COUNTS}, got {views!r}")


#: the resolutions [dots per inch] a frame may have (600: 6144 x 5760 px for 4 views)
DPI_RANGE = (30.0, 600.0)


def check_dpi(dpi: float) -> None:
    """Raise :class:`ScenarioError` unless ``dpi`` is finite and within :data:`DPI_RANGE`."""
    real(dpi, "dpi", low=DPI_RANGE[0], high=DPI_RANGE[1], error=ScenarioError)


class Scene:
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
