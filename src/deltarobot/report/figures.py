"""Figures of simulation runs, mirroring the thesis's Figs. 5.15-5.27.

Each function takes :class:`~deltarobot.sim.SimulationResult` objects and writes one
PNG; :func:`run_figures` writes the whole set for one run and :func:`compare_figures`
the overlays of several controllers. Angles are shown in rad, lengths in mm,
torques in N m.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from ..run_folder import save_figure
from ..sim.result import SimulationResult

MM = 1e3
JOINTS = ("joint 1", "joint 2", "joint 3")


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def _per_joint(
    results: Sequence[SimulationResult],
    labels: Sequence[str],
    series: str,
    ylabel: str,
    title: str,
    path: Path,
    reference: str | None = None,
) -> Path:
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for j, ax in enumerate(axes):
        if reference is not None:
            ref = getattr(results[0], reference)
            ax.plot(results[0].t, ref[:, j], "k--", lw=1.2, label="reference")
        for res, label in zip(results, labels, strict=True):
            ax.plot(res.t, getattr(res, series)[:, j], lw=1.0, label=label)
        ax.set_ylabel(f"{JOINTS[j]}\n{ylabel}")
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    return _save(fig, path)


def joint_tracking(results: Sequence[SimulationResult], labels: Sequence[str], path: Path) -> Path:
    """Joint angles and their reference (thesis Figs. 5.15, 5.19, 5.25)."""
    return _per_joint(results, labels, "q", "θ [rad]", "Joint tracking", path, reference="q_ref")


def joint_errors(results: Sequence[SimulationResult], labels: Sequence[str], path: Path) -> Path:
    """Joint tracking errors (Figs. 5.23, 5.26)."""
    return _per_joint(results, labels, "e", "e [rad]", "Joint errors q - q_ref", path)


def torques(results: Sequence[SimulationResult], labels: Sequence[str], path: Path) -> Path:
    """Control torques (Figs. 5.16, 5.18, 5.27)."""
    return _per_joint(results, labels, "tau", "τ [N m]", "Control torques", path)


def sliding_variables(
    results: Sequence[SimulationResult], labels: Sequence[str], path: Path
) -> Path:
    """Sliding variables (Fig. 5.22)."""
    return _per_joint(results, labels, "s", "s", "Sliding variables", path)


def paths(results: Sequence[SimulationResult], labels: Sequence[str], path: Path) -> Path:
    """3-D and XY paths of the platform against the reference (Figs. 5.17, 5.20, 5.24)."""
    fig = plt.figure(figsize=(11, 5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    axy = fig.add_subplot(1, 2, 2)
    ref = results[0].p_ref * MM
    ax3.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=1.2, label="reference")
    axy.plot(ref[:, 0], ref[:, 1], "k--", lw=1.2, label="reference")
    for res, label in zip(results, labels, strict=True):
        p = res.p * MM
        ax3.plot(p[:, 0], p[:, 1], p[:, 2], lw=1.0, label=label)
        axy.plot(p[:, 0], p[:, 1], lw=1.0, label=label)
    # z errors are sub-millimetre: keep at least a 40 mm z window so a flat path looks flat
    z_all = np.concatenate([ref[:, 2], *[r.p[:, 2] * MM for r in results]])
    z_mid, z_half = 0.5 * (z_all.max() + z_all.min()), max(20.0, 0.55 * np.ptp(z_all))
    ax3.set_zlim(z_mid - z_half, z_mid + z_half)
    ax3.set_xlabel("x [mm]")
    ax3.set_ylabel("y [mm]")
    ax3.set_zlabel("z [mm]")
    ax3.set_title("Platform path")
    axy.set_xlabel("x [mm]")
    axy.set_ylabel("y [mm]")
    axy.set_aspect("equal", adjustable="datalim")
    axy.grid(alpha=0.3)
    axy.set_title("XY path")
    axy.legend(fontsize=8)
    return _save(fig, path)


def xyz_errors(results: Sequence[SimulationResult], labels: Sequence[str], path: Path) -> Path:
    """End-effector errors per axis (Fig. 5.21)."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for j, ax in enumerate(axes):
        for res, label in zip(results, labels, strict=True):
            ax.plot(res.t, (res.p[:, j] - res.p_ref[:, j]) * MM, lw=1.0, label=label)
        ax.set_ylabel(f"{'xyz'[j]} error [mm]")
        ax.grid(alpha=0.3)
    axes[0].set_title("End-effector errors p - p_ref")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    return _save(fig, path)


def adaptive_estimates(result: SimulationResult, path: Path) -> Path | None:
    """Internal states of the controller (ANFTSMC's b̂), if it has any."""
    if result.z.shape[1] == 0:
        return None
    fig, ax = plt.subplots(figsize=(8, 4))
    for j, name in enumerate(result.state_names):
        ax.plot(result.t, result.z[:, j], lw=1.0, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("estimate")
    ax.set_title("Adaptive estimates")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    return _save(fig, path)


def run_figures(result: SimulationResult, directory: Path) -> list[Path]:
    """Every figure of one run, written into ``directory``; returns the paths."""
    label = [str(result.info.get("controller", "run"))]
    out = [
        joint_tracking([result], label, directory / "joint_tracking.png"),
        joint_errors([result], label, directory / "joint_errors.png"),
        torques([result], label, directory / "torques.png"),
        paths([result], label, directory / "paths.png"),
        xyz_errors([result], label, directory / "xyz_errors.png"),
        sliding_variables([result], label, directory / "sliding_variables.png"),
    ]
    extra = adaptive_estimates(result, directory / "adaptive_estimates.png")
    return out + ([extra] if extra else [])


def compare_figures(
    results: Sequence[SimulationResult], labels: Sequence[str], directory: Path
) -> list[Path]:
    """Overlay figures of several runs of the same scenario (Figs. 5.24-5.27)."""
    return [
        joint_tracking(results, labels, directory / "compare_joint_tracking.png"),
        joint_errors(results, labels, directory / "compare_joint_errors.png"),
        torques(results, labels, directory / "compare_torques.png"),
        paths(results, labels, directory / "compare_paths.png"),
        xyz_errors(results, labels, directory / "compare_xyz_errors.png"),
    ]
