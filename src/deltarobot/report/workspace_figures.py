"""Figures of a :class:`~deltarobot.workspace.Workspace`: dexterity maps and the cylinder.

Two figures, drawn headless on bare :class:`matplotlib.figure.Figure` objects (Agg
canvas, no pyplot), :func:`workspace_slices` and :func:`workspace_samples` (in a notebook
a Figure displays itself), which :func:`plot_workspace` writes as PNGs:

* ``workspace_slices.png``: dexterity ``1/κ`` on the horizontal slice through the
  cylinder's mid height and on the vertical slice ``y = 0``; the usable boundary
  (``κ = condition_max``) as a contour, the cylinder outlined, and on the vertical
  slice the usable disc radius of every search layer.
* ``workspace_samples.png``: the joint-space samples projected on XY and XZ,
  coloured by dexterity, with the cylinder.

Lengths are drawn in millimetres.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import QuadMesh
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle

from ..run_folder import save_figure
from ..workspace import Cylinder, Workspace

MM = 1e3
CMAP = "viridis"


def _dexterity(cond: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.isfinite(cond), 1.0 / cond, np.where(np.isnan(cond), np.nan, 0.0))


def _map(ax: Axes, u: np.ndarray, v: np.ndarray, cond: np.ndarray, kmax: float) -> QuadMesh:
    dex = _dexterity(cond).T  # rows along v for imshow/pcolormesh
    mesh = ax.pcolormesh(u * MM, v * MM, dex, cmap=CMAP, vmin=0.0, vmax=1.0, shading="nearest")
    if np.isfinite(dex).any():
        ax.contour(
            u * MM,
            v * MM,
            np.nan_to_num(dex, nan=0.0),
            levels=[1.0 / kmax],
            colors="white",
            linewidths=1.0,
            linestyles="--",
        )
    ax.set_aspect("equal")
    return mesh


def _outline_cylinder(ax_xy: Axes, ax_xz: Axes, cyl: Cylinder) -> None:
    """The cylinder in red: its disc in the top view, its section in the front view."""
    ax_xy.add_patch(Circle((0, 0), cyl.radius * MM, fill=False, color="red", lw=1.5))
    ax_xz.add_patch(
        Rectangle(
            (-cyl.radius * MM, cyl.z_min * MM),
            cyl.diameter * MM,
            cyl.height * MM,
            fill=False,
            color="red",
            lw=1.5,
        )
    )


def workspace_slices(ws: Workspace) -> Figure:
    """Dexterity on the XY slice through the cylinder's mid height and the XZ slice
    ``y = 0``, the usable boundary, the cylinder and each layer's usable radius [mm]."""
    cyl = ws.cylinder
    fig = Figure(figsize=(12, 5.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax_xy, ax_xz = fig.subplots(1, 2)
    mesh = _map(ax_xy, ws.xy_x, ws.xy_y, ws.xy_condition, ws.condition_max)
    ax_xy.set(
        xlabel="x [mm]",
        ylabel="y [mm]",
        title=f"XY slice at z = {ws.xy_z * MM:.0f} mm",
    )
    _map(ax_xz, ws.xz_x, ws.xz_z, ws.xz_condition, ws.condition_max)
    rho = np.where(ws.layer_radius > 0, ws.layer_radius, np.nan)  # no disc: no line
    for sign in (-1.0, 1.0):
        ax_xz.plot(sign * rho * MM, ws.layer_z * MM, color="orange", lw=0.8, ls=":")
    ax_xz.set(xlabel="x [mm]", ylabel="z [mm]", title="XZ slice at y = 0")
    _outline_cylinder(ax_xy, ax_xz, cyl)
    fig.colorbar(mesh, ax=[ax_xy, ax_xz], label="dexterity 1/κ(J)", shrink=0.85)
    fig.suptitle(
        f"{ws.robot.name}: usable where κ ≤ {ws.condition_max:g} (dashed); cylinder "
        f"Ø {cyl.diameter * MM:.0f} mm × {cyl.height * MM:.0f} mm (red); "
        f"layer radius (dotted)"
    )
    return fig


def workspace_samples(ws: Workspace) -> Figure:
    """The joint-space samples projected on XY and XZ, coloured by dexterity, with the
    cylinder [mm]."""
    cyl = ws.cylinder
    p = ws.samples_p * MM
    dex = _dexterity(ws.samples_condition)
    order = np.argsort(-dex)  # draw the poorly conditioned points on top
    fig = Figure(figsize=(12, 5.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax_xy, ax_xz = fig.subplots(1, 2)
    sc = ax_xy.scatter(p[order, 0], p[order, 1], c=dex[order], s=2, cmap=CMAP, vmin=0, vmax=1, lw=0)
    ax_xy.set(xlabel="x [mm]", ylabel="y [mm]", title="joint-space samples, top view")
    ax_xy.set_aspect("equal")
    ax_xz.scatter(p[order, 0], p[order, 2], c=dex[order], s=2, cmap=CMAP, vmin=0, vmax=1, lw=0)
    ax_xz.set(xlabel="x [mm]", ylabel="z [mm]", title="joint-space samples, front view")
    ax_xz.set_aspect("equal")
    _outline_cylinder(ax_xy, ax_xz, cyl)
    fig.colorbar(sc, ax=[ax_xy, ax_xz], label="dexterity 1/κ(J)", shrink=0.85)
    fig.suptitle(f"{ws.robot.name}: {len(p)} elbow-out poses within the joint limits")
    return fig


def plot_workspace(ws: Workspace, out_dir: str | Path, dpi: int = 120) -> list[Path]:
    """Write ``workspace_slices.png`` and ``workspace_samples.png`` into ``out_dir``.

    Parameters
    ----------
    ws : Workspace
        Result of :func:`deltarobot.workspace.analyse_workspace`.
    out_dir : str or Path
        Directory, created if missing.
    dpi : int
        Resolution of the PNGs.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    OSError
        ``out_dir`` cannot be created or written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, build in (
        ("workspace_slices.png", workspace_slices),
        ("workspace_samples.png", workspace_samples),
    ):
        fig = build(ws)
        path = out / name
        save_figure(fig, path, dpi=dpi)
        paths.append(path)
    return paths
