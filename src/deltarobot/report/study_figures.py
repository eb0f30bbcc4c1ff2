"""Figures of studies: metric distributions, gain heat maps, Pareto fronts, tuning history.

Inputs are plain arrays and row dictionaries (the rows of a study's ``results.csv``),
so the figures can be redrawn from the file alone. Each function returns a
:class:`~matplotlib.figure.Figure` on its own Agg canvas (a notebook shows it; no pyplot
state is touched), and :func:`save` writes one to a PNG, as the studies do. Errors are
shown in mrad, torques in N m, chattering in N m/s.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib.colors
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import ArrayLike

from ..run_folder import save_figure

#: display scale and unit of a metric column, by its name's start (the name ends in the
#: SI unit its file holds: ``rms_joint_error_rad`` in rad, shown in mrad; docs/metrics.md)
_UNITS = (
    ("rms_joint_error_rad", 1e3, "mrad"),
    ("max_joint_error_rad", 1e3, "mrad"),
    ("rms_xyz_error_m", 1e3, "mm"),
    ("max_xyz_error_m", 1e3, "mm"),
    ("peak_torque_Nm", 1.0, "N m"),
    ("peak_steady_torque_Nm", 1.0, "N m"),
    ("rms_torque_Nm", 1.0, "N m"),
    ("chattering_Nm_per_s", 1.0, "N m/s"),
    ("control_energy_J", 1.0, "J"),
    ("convergence_time_s", 1.0, "s"),
    ("peak_current_A", 1.0, "A"),
    ("rms_current_A", 1.0, "A"),
    ("electrical_energy_J", 1.0, "J"),
    ("copper_loss_J", 1.0, "J"),
    ("shaft_work_J", 1.0, "J"),
)
#: the SI suffixes of the names above
_SI = ("_Nm_per_s", "_rad", "_Nm", "_m", "_s", "_J", "_A")


def unit(column: str) -> tuple[float, str]:
    """Display scale and unit of a metric column (1 and '' if unknown)."""
    for prefix, scale, name in _UNITS:
        if column.startswith(prefix):
            return scale, name
    return 1.0, ""


def label(column: str) -> str:
    """A metric column's name as tables and figures show it beside its display unit
    (:func:`unit`): without the SI suffix, so that no label says rad beside mrad
    (``rms_joint_error_rad_1`` → ``rms_joint_error_1``)."""
    for prefix, _, _ in _UNITS:
        if column.startswith(prefix):
            base = next(prefix[: -len(si)] for si in _SI if prefix.endswith(si))
            return base + column[len(prefix) :]
    return column


def _figure(**subplots: Any) -> tuple[Figure, Any]:
    """A new figure on the Agg canvas (no pyplot: importing this module leaves a
    notebook's backend alone) and its axes, ``Figure.subplots(**subplots)``."""
    figsize = subplots.pop("figsize")
    fig = Figure(figsize=figsize, layout="tight")  # laid out when drawn: shown or saved
    FigureCanvasAgg(fig)
    return fig, fig.subplots(**subplots)


#: margins [in] of a panel of :func:`_panel_grid`: room for its tick labels and axis
#: label on the left and below, for its title above, and a gap on the right
_PANEL_MARGINS = {"left": 0.75, "bottom": 0.55, "top": 0.35, "right": 0.2}
#: heights [in] above the panels: of a line of the figure's title, of its legend's line
_TITLE_LINE, _LEGEND_LINE = 0.25, 0.35


def _panel_grid(
    nrows: int, ncols: int, panel: tuple[float, float], header: float = 0.0
) -> tuple[Figure, Any]:
    """A figure of ``nrows × ncols`` panels of ``panel`` = (width, height) [in] each under
    a ``header`` [in] for its title and legend, laid out by fixed margins
    (:data:`_PANEL_MARGINS`) instead of matplotlib's tight layout, which draws the figure
    an extra time to measure it: for the study figures, whose labels have a known size,
    that halves the cost of saving them."""
    m = _PANEL_MARGINS
    width, height = panel[0] * ncols, panel[1] * nrows + header
    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    inner_w = panel[0] - m["left"] - m["right"]
    inner_h = panel[1] - m["bottom"] - m["top"]
    fig.subplots_adjust(
        left=m["left"] / width,
        right=1.0 - m["right"] / width,
        bottom=m["bottom"] / height,
        top=1.0 - (m["top"] + header) / height,
        wspace=(m["left"] + m["right"]) / inner_w,
        hspace=(m["bottom"] + m["top"]) / inner_h,
    )
    return fig, fig.subplots(nrows=nrows, ncols=ncols, squeeze=False)


#: the width [in] of a character of a figure's title, taken generously, and of its legend
_TITLE_CHAR, _LEGEND_WIDTH = 0.12, 2.0

Legend = tuple[list[Any], list[str]]


def _header_layout(title: str, legend: Legend | None, width: float) -> tuple[str, float, float]:
    """How a figure ``width`` [in] wide heads its panels: the title wrapped to the width,
    the header's height [in], and how far below its top the legend sits [in] (0: right
    of a one-line title, or alone)."""
    room = width - _PANEL_MARGINS["left"] - _PANEL_MARGINS["right"]  # [in]
    chars = max(12, int(room / _TITLE_CHAR))
    wrapped = textwrap.fill(title, chars) if title else ""
    n_title = wrapped.count("\n") + 1 if wrapped else 0
    title_height = _TITLE_LINE * n_title + (0.1 if n_title else 0.0)
    if legend is None:
        return wrapped, title_height, 0.0
    if n_title == 0 or (n_title == 1 and _TITLE_CHAR * len(wrapped) + _LEGEND_WIDTH < room):
        return wrapped, max(title_height, _LEGEND_LINE), 0.0
    return wrapped, title_height + _LEGEND_LINE, title_height


def _header(fig: Figure, title: str, legend: Legend | None) -> None:
    """The figure's ``title`` (left) and ``legend`` (handles, labels; right) in the header
    :func:`_header_layout` made room for."""
    width, height = fig.get_size_inches()
    wrapped, _, below = _header_layout(title, legend, width)
    if wrapped:
        x = _PANEL_MARGINS["left"] / width
        fig.suptitle(wrapped, x=x, y=1.0 - 0.05 / height, ha="left", va="top")
    if legend:
        fig.legend(
            *legend, loc="upper right", ncols=len(legend[1]), fontsize=8, frameon=False,
            bbox_to_anchor=(1.0 - _PANEL_MARGINS["right"] / width, 1.0 - below / height),
        )  # fmt: skip


def save(fig: Figure, path: Path) -> Path:
    """Write a figure of this module to ``path`` (PNG at 110 dpi), atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=110)
    return path


def _values(rows: Sequence[Mapping[str, Any]], column: str) -> np.ndarray:
    vals = []
    for r in rows:
        if r.get("status") != "ok":
            continue
        try:
            v = float(r[column])
        except (TypeError, ValueError, KeyError):
            continue
        if math.isfinite(v):
            vals.append(v)
    return np.asarray(vals, dtype=float)


def _grid(n: int) -> tuple[int, int]:
    cols = min(3, max(1, n))
    return math.ceil(n / cols), cols


def histograms(
    rows: Sequence[Mapping[str, Any]], columns: Sequence[str], title: str = ""
) -> Figure:
    """One histogram per metric column over the finished runs, with p95 and worst marked."""
    nr, nc = _grid(len(columns))
    data = [_values(rows, col) * unit(col)[0] for col in columns]
    marks = [Line2D([], [], color="C1", ls="--", lw=1), Line2D([], [], color="C3", lw=1)]
    legend = (marks, ["p95", "worst"]) if any(v.size for v in data) else None
    fig, axes = _panel_grid(nr, nc, (4.2, 3.0), _header_layout(title, legend, 4.2 * nc)[1])
    for ax, col, v in zip(axes.flat, columns, data, strict=False):
        name = unit(col)[1]
        if v.size:
            bins = min(40, max(5, int(math.sqrt(v.size)) + 1))
            ax.hist(v, bins=bins, color="C0", alpha=0.8, histtype="stepfilled")
            ax.axvline(np.percentile(v, 95), color="C1", ls="--", lw=1)
            ax.axvline(v.max(), color="C3", lw=1)
        else:
            ax.text(0.5, 0.5, "no finite values", ha="center", transform=ax.transAxes)
        ax.set_xlabel(f"{label(col)} [{name}]" if name else col, fontsize=8)
        ax.set_ylabel("runs")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(columns) :]:
        ax.set_visible(False)
    _header(fig, title, legend)  # one legend for every panel, instead of one per panel
    return fig


def boxplots(rows: Sequence[Mapping[str, Any]], groups: Mapping[str, Sequence[str]]) -> Figure:
    """Box plots (whiskers 5-95 %, worst as a dot) of groups of columns (e.g. per joint)."""
    nr, nc = _grid(len(groups))
    fig, axes = _panel_grid(nr, nc, (4.2, 3.2))
    for ax, (group, cols) in zip(axes.flat, groups.items(), strict=False):
        scale, name = unit(cols[0])
        data = [_values(rows, c) * scale for c in cols]
        if any(d.size for d in data):
            ax.boxplot(
                [d if d.size else np.array([np.nan]) for d in data],
                whis=(5, 95),
                showfliers=False,
            )
            for i, d in enumerate(data, start=1):
                if d.size:
                    ax.plot(i, d.max(), "r.", ms=6)
            ax.set_xticks(range(1, len(cols) + 1), [c.rsplit("_", 1)[-1] for c in cols])
        ax.set_title(f"{group} [{name}]" if name else group, fontsize=9)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(groups) :]:
        ax.set_visible(False)
    return fig


def heatmap(
    x: ArrayLike,
    y: ArrayLike,
    values: ArrayLike,
    *,
    xlabel: str,
    ylabel: str,
    title: str,
    colorbar: str = "",
    log_color: bool = False,
) -> Figure:
    """A heat map of ``values`` (ny, nx) over the gain grid ``x`` (nx,) × ``y`` (ny,).

    Cells that are not finite (every run diverged or the gains were invalid) are
    crossed out.
    """
    xv = np.asarray(x, dtype=float)
    yv = np.asarray(y, dtype=float)
    z = np.asarray(values, dtype=float)
    fig, ax = _figure(figsize=(6.4, 4.8))
    finite = np.isfinite(z)
    show = np.where(finite, z, np.nan)
    norm = None
    if log_color and finite.any() and np.nanmin(show) > 0:
        norm = matplotlib.colors.LogNorm(vmin=np.nanmin(show), vmax=np.nanmax(show))
    im = ax.imshow(show, origin="lower", aspect="auto", cmap="viridis", norm=norm)
    fig.colorbar(im, ax=ax, label=colorbar)
    for iy in range(z.shape[0]):
        for ix in range(z.shape[1]):
            if not finite[iy, ix]:
                ax.text(ix, iy, "×", ha="center", va="center", color="red", fontsize=12)
    ax.set_xticks(range(xv.size), [f"{v:.3g}" for v in xv], rotation=45, fontsize=8)
    ax.set_yticks(range(yv.size), [f"{v:.3g}" for v in yv], fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    return fig


def sweep_lines(
    x: ArrayLike,
    series: Mapping[str, ArrayLike],
    *,
    xlabel: str,
    log_x: bool = False,
) -> Figure:
    """One panel per series (e.g. mean RMS, chattering) against one swept gain."""
    xv = np.asarray(x, dtype=float)
    n = len(series)
    fig, axes = _figure(nrows=n, ncols=1, figsize=(6.4, 2.4 * n), sharex=True, squeeze=False)
    for ax, (label, ys) in zip(axes[:, 0], series.items(), strict=True):
        ax.plot(xv, np.asarray(ys, dtype=float), "o-")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        if log_x:
            ax.set_xscale("log")
    axes[-1, 0].set_xlabel(xlabel)
    return fig


def pareto(
    families: Mapping[str, tuple[ArrayLike, ArrayLike, ArrayLike]],
    *,
    title: str = "Tracking RMS against chattering",
) -> Figure:
    """Every gain point (dots) and each family's non-dominated front (line).

    ``families[name] = (rms [rad], chattering [N m/s], on_front (bool))`` per point.
    """
    fig, ax = _figure(figsize=(6.8, 4.8))
    for i, (name, (rms, chat, front)) in enumerate(families.items()):
        r = np.asarray(rms, dtype=float) * 1e3
        c = np.asarray(chat, dtype=float)
        f = np.asarray(front, dtype=bool)
        ok = np.isfinite(r) & np.isfinite(c)
        color = f"C{i}"
        ax.scatter(r[ok], c[ok], s=14, color=color, alpha=0.35)
        order = np.argsort(r[f & ok])
        ax.plot(r[f & ok][order], c[f & ok][order], "o-", color=color, label=f"{name} front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("joint RMS error (mean over samples) [mrad]")
    ax.set_ylabel("chattering index (mean over samples) [N m/s]")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    return fig


def tuning_history(costs: ArrayLike, *, start: float | None = None) -> Figure:
    """Cost of every evaluation and the best so far."""
    c = np.asarray(costs, dtype=float)
    fig, ax = _figure(figsize=(6.4, 3.6))
    shown = np.where(np.isfinite(c), c, np.nan)
    ax.plot(np.arange(1, c.size + 1), shown, ".", color="C0", label="evaluation")
    best = np.fmin.accumulate(np.where(np.isfinite(c), c, np.inf))
    ax.plot(
        np.arange(1, c.size + 1),
        np.where(np.isfinite(best), best, np.nan),
        "-",
        color="C1",
        label="best so far",
    )
    if start is not None and math.isfinite(start):
        ax.axhline(start, color="k", ls="--", lw=1, label="start")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("cost")
    if np.nanmin(shown) > 0 if np.isfinite(shown).any() else False:
        ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend()
    return fig
