"""Figures of simulation runs, mirroring the thesis's Figs. 5.15-5.27.

Each plot function takes one run or a sequence of runs (a
:class:`~deltarobot.sim.SimulationResult`, e.g. from ``dr.simulate`` or ``dr.load_run``),
draws it and returns the matplotlib :class:`~matplotlib.figure.Figure`, so that a notebook
can restyle or combine it; ``ax`` draws into axes of your own instead (one
:class:`~matplotlib.axes.Axes` takes the three joints together, a sequence of three takes
one joint each). :data:`PLOTS` names them (``result.plot(kind)``); :func:`run_figures`
writes the set of one run as PNGs, :func:`compare_figures` the overlays of several.
Units are those of the tables (docs/metrics.md): angles in rad, joint errors in mrad,
lengths and path errors in mm, torques in N m.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol, cast

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..run_folder import save_figure, sliding_unit

MM = 1e3
MRAD = 1e3
JOINTS = ("joint 1", "joint 2", "joint 3")
FloatArray = NDArray[np.float64]
#: the smallest z window of a path figure [mm], so that a flat path looks flat
Z_WINDOW_MM = 40.0


class Run(Protocol):
    """What a figure reads of a run (a :class:`~deltarobot.sim.SimulationResult`): the
    (N,) time [s], the (N, 3) series, the (N, n) states and their names, the info."""

    @property
    def t(self) -> FloatArray: ...
    @property
    def q(self) -> FloatArray: ...
    @property
    def q_ref(self) -> FloatArray: ...
    @property
    def tau(self) -> FloatArray: ...
    @property
    def s(self) -> FloatArray: ...
    @property
    def p(self) -> FloatArray: ...
    @property
    def p_ref(self) -> FloatArray: ...
    @property
    def z(self) -> FloatArray: ...
    @property
    def e(self) -> FloatArray: ...
    @property
    def state_names(self) -> tuple[str, ...]: ...
    @property
    def info(self) -> dict[str, Any]: ...


Runs = Run | Sequence[Run]
AxesArg = Axes | Sequence[Axes] | None


def _runs(results: Runs, labels: Sequence[str] | None) -> tuple[list[Run], list[str]]:
    runs = [cast(Run, results)] if hasattr(results, "t") else list(cast(Sequence[Run], results))
    if not runs:
        raise ValueError("no runs to plot: give a SimulationResult or a non-empty sequence")
    names = [str(r.info.get("controller", f"run {k + 1}")) for k, r in enumerate(runs)]
    if labels is not None and len(labels) != len(runs):
        raise ValueError(f"{len(labels)} labels for {len(runs)} runs: give one label per run")
    return runs, list(names if labels is None else labels)


def _axes(ax: AxesArg, n: int, figsize: tuple[float, float]) -> tuple[Figure, list[Axes]]:
    """The figure and ``n`` axes to draw into: new ones stacked (shared time), ``ax``
    repeated ``n`` times, or the ``n`` axes of the sequence ``ax``."""
    if ax is None:
        fig = Figure(figsize=figsize, layout="tight")
        axes = list(fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0])
        return fig, axes
    if isinstance(ax, Axes):
        return cast(Figure, ax.get_figure(root=True)), [ax] * n
    axes = list(ax)
    if len(axes) != n:
        raise ValueError(f"ax: give one Axes or a sequence of {n}, got {len(axes)}")
    return cast(Figure, axes[0].get_figure(root=True)), axes


def _per_joint(
    results: Runs,
    labels: Sequence[str] | None,
    ax: AxesArg,
    series: Callable[[Run], FloatArray],
    ylabel: str,
    title: str,
    reference: Callable[[Run], FloatArray] | None = None,
    log: bool = False,
    panels: Sequence[str] = JOINTS,
) -> Figure:
    runs, names = _runs(results, labels)
    fig, axes = _axes(ax, 3, (8, 7))
    shared = len(set(map(id, axes))) == 1
    for j, a in enumerate(axes):
        suffix = f", {panels[j]}" if shared else ""
        if reference is not None:
            a.plot(runs[0].t, reference(runs[0])[:, j], "k--", lw=1.2, label=f"reference{suffix}")
        for res, name in zip(runs, names, strict=True):
            y = series(res)[:, j]
            a.plot(res.t, np.abs(y) if log else y, lw=1.0, label=f"{name}{suffix}")
        if log:  # |e| dips to 0 at each crossing: keep the axis to 1 % of the smallest RMS
            rms = [float(np.sqrt(np.mean(series(r)[:, j] ** 2))) for r in runs]
            a.set_yscale("log")
            if min(rms) > 0:
                a.set_ylim(bottom=0.01 * min(rms))
        a.set_ylabel(ylabel if shared else f"{panels[j]}\n{ylabel}")
        a.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    return fig


def joint_tracking(
    results: Runs, labels: Sequence[str] | None = None, *, ax: AxesArg = None
) -> Figure:
    """Joint angles [rad] and their reference (thesis Figs. 5.15, 5.19, 5.25)."""
    return _per_joint(
        results, labels, ax, lambda r: r.q, "θ [rad]", "Joint tracking", reference=lambda r: r.q_ref
    )


def joint_errors(
    results: Runs, labels: Sequence[str] | None = None, *, ax: AxesArg = None, log: bool = False
) -> Figure:
    """Joint tracking errors q − q_ref [mrad] (Figs. 5.23, 5.26); ``log``: |e| on a log
    scale, so that runs orders of magnitude apart stay readable."""
    ylabel = "|e| [mrad]" if log else "e [mrad]"
    return _per_joint(
        results, labels, ax, lambda r: r.e * MRAD, ylabel, "Joint errors q − q_ref", log=log
    )


def torques(results: Runs, labels: Sequence[str] | None = None, *, ax: AxesArg = None) -> Figure:
    """Applied joint torques [N m] (Figs. 5.16, 5.18, 5.27)."""
    return _per_joint(results, labels, ax, lambda r: r.tau, "τ [N m]", "Control torques")


def sliding_variables(
    results: Runs, labels: Sequence[str] | None = None, *, ax: AxesArg = None
) -> Figure:
    """Sliding variables σ (Fig. 5.22): rad/s for CSMC, rad for the terminal surfaces,
    the tracking error [rad] for the baselines."""
    runs, names = _runs(results, labels)
    units = {sliding_unit(str(r.info.get("controller", ""))) for r in runs}
    unit = f" [{units.pop()}]" if len(units) == 1 and "" not in units else ""
    return _per_joint(
        runs, names, ax, lambda r: r.s, f"sliding variable σ{unit}", "Sliding variables"
    )


def xyz_errors(
    results: Runs, labels: Sequence[str] | None = None, *, ax: AxesArg = None, log: bool = False
) -> Figure:
    """Platform position errors p − p_ref per axis [mm] (Fig. 5.21); ``log`` as in
    :func:`joint_errors`."""
    return _per_joint(
        results,
        labels,
        ax,
        lambda r: (r.p - r.p_ref) * MM,
        "|error| [mm]" if log else "error [mm]",
        "Platform errors p − p_ref",
        log=log,
        panels=("x", "y", "z"),
    )


def paths(results: Runs, labels: Sequence[str] | None = None, *, ax: AxesArg = None) -> Figure:
    """3-D and XY paths of the platform [mm] against the reference (Figs. 5.17, 5.20,
    5.24). The 3-D axes are equal (a cube around the path, at least
    :data:`Z_WINDOW_MM` a side), so that micrometre errors look as small as they are.
    ``ax``: a 3-D Axes (``projection="3d"``) takes the 3-D path, a plain one the XY path,
    a sequence of the two both."""
    runs, names = _runs(results, labels)
    if ax is None:
        fig = Figure(figsize=(11, 5), layout="tight")
        axes = [fig.add_subplot(1, 2, 1, projection="3d"), fig.add_subplot(1, 2, 2)]
    else:
        axes = [ax] if isinstance(ax, Axes) else list(ax)
        fig = cast(Figure, axes[0].get_figure(root=True))
    for a in axes:
        (_path_3d if a.name == "3d" else _path_xy)(a, runs, names)
    return fig


def _path_3d(ax3: Any, runs: Sequence[Run], names: Sequence[str]) -> None:
    ref = runs[0].p_ref * MM
    ax3.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=1.2, label="reference")
    for res, name in zip(runs, names, strict=True):
        p = res.p * MM
        ax3.plot(p[:, 0], p[:, 1], p[:, 2], lw=1.0, label=name)
    pts = np.concatenate([ref, *[r.p * MM for r in runs]])
    mid = 0.5 * (pts.max(axis=0) + pts.min(axis=0))
    half = max(0.5 * Z_WINDOW_MM, 0.55 * float(np.ptp(pts, axis=0).max()))
    for axis, centre in zip("xyz", mid, strict=True):
        getattr(ax3, f"set_{axis}lim")(centre - half, centre + half)
        getattr(ax3, f"set_{axis}label")(f"{axis} [mm]")
    ax3.set_box_aspect((1, 1, 1))
    ax3.set_title("Platform path")


def _path_xy(axy: Axes, runs: Sequence[Run], names: Sequence[str]) -> None:
    ref = runs[0].p_ref * MM
    axy.plot(ref[:, 0], ref[:, 1], "k--", lw=1.2, label="reference")
    for res, name in zip(runs, names, strict=True):
        axy.plot(res.p[:, 0] * MM, res.p[:, 1] * MM, lw=1.0, label=name)
    axy.set_xlabel("x [mm]")
    axy.set_ylabel("y [mm]")
    axy.set_aspect("equal", adjustable="datalim")
    axy.grid(alpha=0.3)
    axy.set_title("XY path")
    axy.legend(fontsize=8)


#: what a group of controller states is, by the prefix of its names (``b0_hat`` of
#: ``b0_hat_1``), with its unit
STATE_GROUPS = {
    "b0_hat": "adaptive b̂0 [rad/s²]",
    "b1_hat": "adaptive b̂1 [1/s²]",
    "b2_hat": "adaptive b̂2 [1/rad]",
    "q_hat": "observer q̂ [rad]",
    "dq_hat": "observer q̇̂ [rad/s]",
    "f_hat": "observer f̂ [rad/s²]",
    "w": "super-twisting w [rad/s²]",
    "dq_prev": "TDE q̇ of the last sample [rad/s]",
    "tau_prev": "TDE τ of the last sample [N m]",
    "h_hat": "TDE Ĥ [N m]",
    "e1_0": "initial error e1(0) [rad]",
    "e2_0": "initial error e2(0) [rad/s]",
}


def state_groups(names: Sequence[str]) -> dict[str, list[int]]:
    """The columns of the controller states ``names`` grouped by name prefix, in order."""
    groups: dict[str, list[int]] = {}
    for j, name in enumerate(names):
        groups.setdefault(name.rsplit("_", 1)[0] if name[-1:].isdigit() else name, []).append(j)
    return groups


def adaptive_estimates(result: Run, *, ax: AxesArg = None) -> Figure:
    """The controller's internal states against time (ANFTSMC's b̂, an observer's q̂, q̇̂,
    f̂, …), one panel per group of states with its unit (one Axes or one per group).

    Raises
    ------
    ValueError
        The controller has no internal states.
    """
    if result.z.shape[1] == 0:
        raise ValueError(f"controller {result.info.get('controller')!r} has no internal states")
    groups = state_groups(result.state_names)
    fig, axes = _axes(ax, len(groups), (8, 1.2 + 1.8 * len(groups)))
    for a, (prefix, columns) in zip(axes, groups.items(), strict=True):
        for j in columns:
            a.plot(result.t, result.z[:, j], lw=1.0, label=result.state_names[j])
        a.set_ylabel(STATE_GROUPS.get(prefix, prefix), fontsize=8)
        a.grid(alpha=0.3)
        a.legend(fontsize=7, ncol=3, loc="upper right")
    axes[0].set_title("Controller states")
    axes[-1].set_xlabel("time [s]")
    return fig


#: the plots of one run by name (``result.plot(kind)``)
PLOTS: dict[str, Callable[..., Figure]] = {
    "joint_tracking": joint_tracking,
    "joint_errors": joint_errors,
    "torques": torques,
    "paths": paths,
    "xyz_errors": xyz_errors,
    "sliding_variables": sliding_variables,
    "adaptive_estimates": adaptive_estimates,
}


def plot(result: Run, kind: str = "joint_errors", **options: Any) -> Figure:
    """The figure ``kind`` (one of :data:`PLOTS`) of ``result``; ``options`` go to it
    (``ax=``, ``log=``)."""
    try:
        fn = PLOTS[kind]
    except KeyError:
        raise ValueError(f"unknown plot {kind!r}; choose from {', '.join(PLOTS)}") from None
    return fn(result, **options)


def _save(fig: Figure, path: Path) -> Path:
    save_figure(fig, path, dpi=110)
    return path


def run_figures(result: Run, directory: Path) -> list[Path]:
    """Every figure of one run, written into ``directory`` as ``<kind>.png``; returns the
    paths (no ``adaptive_estimates.png`` for a controller without states)."""
    kinds = [k for k in PLOTS if k != "adaptive_estimates" or result.z.shape[1]]
    return [_save(PLOTS[k](result), Path(directory) / f"{k}.png") for k in kinds]


def compare_figures(results: Sequence[Run], labels: Sequence[str], directory: Path) -> list[Path]:
    """Overlay figures of several runs (Figs. 5.24-5.27) as ``compare_<kind>.png``; the
    errors on a log scale, so that every run stays readable beside a far worse one."""
    directory = Path(directory)
    figs = {
        "joint_tracking": joint_tracking(results, labels),
        "joint_errors": joint_errors(results, labels, log=True),
        "torques": torques(results, labels),
        "paths": paths(results, labels),
        "xyz_errors": xyz_errors(results, labels, log=True),
    }
    return [_save(fig, directory / f"compare_{k}.png") for k, fig in figs.items()]
