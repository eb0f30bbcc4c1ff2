"""Figures of a run with the drive chain in the loop (docs/drive.md).

:func:`currents_figure` (currents and voltages against the drive's limits) and
:func:`backlash_figure` (the gear's deflection against its play, motor against link
angle) return the matplotlib :class:`~matplotlib.figure.Figure`, so that a notebook can
restyle it; :func:`drive_figures` writes both as PNGs into a run folder. The limit lines
carry a ``gid`` (``"peak_current"``, ``"continuous_current"``, ``"bus_voltage"``,
``"backlash"``) that names what they draw.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..drive.model import Drive
from ..sim.result import SimulationResult
from .figures import JOINTS, _save

MRAD = 1e3
#: colours of the limits: the peak and the bus in red, the thermal rating in orange
PEAK_STYLE = {"color": "tab:red", "ls": "--", "lw": 1.2, "zorder": 3}
CONTINUOUS_STYLE = {"color": "tab:orange", "ls": "-.", "lw": 1.4, "zorder": 3}
PLAY_COLOUR = "tab:orange"
#: the motor-against-link panel's window [s], centred on a reversal of the gear
ZOOM_WINDOW_S = 0.02


def _drive_series(
    result: SimulationResult, drive: Drive
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    if result.current is None or result.voltage is None or result.motor_angle is None:
        raise ValueError(
            "the result has no drive series (current, voltage, motor_angle): it ran in "
            "torque mode; simulate a scenario with a [drive] preset"
        )
    if drive.ideal:
        raise ValueError("drive.preset 'ideal' is torque mode: it has no limits to draw")
    return result.current, result.voltage, result.motor_angle


def rms_current(result: SimulationResult) -> tuple[NDArray[np.float64], str]:
    """The run's RMS current per joint [A] and where it comes from: the loop's own, at its
    full rate (``metrics.rms_current_A``), or else that of the logged samples."""
    if "drive" in result.info:
        try:
            rms = result.metrics.rms_current_A
        except ValueError:  # a run too short for the metrics
            rms = None
        if rms is not None:
            return np.asarray(rms, dtype=float), "loop"
    assert result.current is not None
    return np.sqrt(np.mean(result.current**2, axis=0)), "samples"


def currents_figure(result: SimulationResult, drive: Drive) -> Figure:
    """Per joint (columns): the motor current and the run's RMS current (:func:`rms_current`)
    against ±peak and ±continuous current (top row, A), and the motor voltage against ±bus
    voltage (bottom row, V).

    Raises
    ------
    ValueError
        The result ran in torque mode, or ``drive`` is the ideal one.
    """
    current, voltage, _ = _drive_series(result, drive)
    t = result.t
    rms, _ = rms_current(result)
    fig = Figure(figsize=(13, 6.5))
    axes = fig.subplots(2, 3, sharex=True, squeeze=False)
    for j in range(3):
        ax_i, ax_u = axes[0, j], axes[1, j]
        ax_i.plot(t, current[:, j], color="tab:blue", lw=0.6, label="current i")
        ax_i.axhline(rms[j], color="k", lw=1.6, zorder=4, gid="rms_current", label="RMS of the run")
        for sign in (1, -1):
            ax_i.axhline(
                sign * drive.peak_current,
                gid="peak_current",
                label=f"±peak {drive.peak_current:.3g} A" if sign > 0 else None,
                **PEAK_STYLE,
            )
            ax_i.axhline(
                sign * drive.continuous_current,
                gid="continuous_current",
                label=f"±continuous {drive.continuous_current:.3g} A" if sign > 0 else None,
                **CONTINUOUS_STYLE,
            )
        verdict = "above" if rms[j] > drive.continuous_current else "within"
        ax_i.set_title(f"{JOINTS[j]}: RMS {rms[j]:.2f} A, {verdict} continuous", fontsize=10)
        ax_i.set_ylim(-1.12 * drive.peak_current, 1.12 * drive.peak_current)
        ax_u.plot(t, voltage[:, j], color="tab:green", lw=0.6, label="voltage u")
        for sign in (1, -1):
            ax_u.axhline(
                sign * drive.voltage,
                gid="bus_voltage",
                label=f"±bus {drive.voltage:.3g} V" if sign > 0 else None,
                **PEAK_STYLE,
            )
        ax_u.set_ylim(-1.12 * drive.voltage, 1.12 * drive.voltage)
        ax_u.set_xlabel("time [s]")
        for ax in (ax_i, ax_u):
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("motor current i [A]")
    axes[1, 0].set_ylabel("motor voltage u [V]")
    axes[0, 0].legend(loc="lower left", fontsize=7, ncol=2, framealpha=0.9)
    axes[1, 0].legend(loc="lower left", fontsize=7, framealpha=0.9)
    fig.suptitle(f"Drive {drive.preset}: currents and voltages against the limits")
    fig.tight_layout()
    return fig


def _zoom(t: NDArray[np.float64], deflection: NDArray[np.float64], window: float) -> slice:
    """Samples of a ``window`` [s] centred on the reversal of ``deflection`` (a change of
    sign) nearest to the middle of the run, or on the middle where it never reverses."""
    flips = np.flatnonzero(np.sign(deflection[1:]) != np.sign(deflection[:-1]))
    middle = 0.5 * (t[0] + t[-1])
    centre = t[flips[np.argmin(np.abs(t[flips] - middle))]] if flips.size else middle
    start = min(max(centre - 0.5 * window, t[0]), max(t[-1] - window, t[0]))
    lo, hi = np.searchsorted(t, [start, start + window])
    return slice(int(lo), max(int(hi) + 1, int(lo) + 2))


def backlash_figure(
    result: SimulationResult, drive: Drive, window: float = ZOOM_WINDOW_S
) -> Figure:
    """Per joint (rows): the gear's deflection, motor angle minus link angle [mrad], against
    time with the play ±backlash/2 shaded (left); and in a small panel (right) the motor
    angle against the link angle over ``window`` seconds around a reversal of the gear,
    relative to the link angle there [mrad], between the play's edges ``q_m = q ± b/2``
    (dashed): the motor crosses the play where the torque reverses, and winds the gear
    up beyond it.

    Raises
    ------
    ValueError
        The result ran in torque mode, or ``drive`` is the ideal one.
    """
    _, _, motor = _drive_series(result, drive)
    t, q = result.t, result.q
    half = 0.5 * drive.backlash * MRAD
    deflection = (motor - q) * MRAD
    fig = Figure(figsize=(12, 7.5))
    axes = fig.subplots(3, 2, squeeze=False, gridspec_kw={"width_ratios": [3, 1]})
    for j in range(3):
        ax_t, ax_z = axes[j, 0], axes[j, 1]
        ax_t.axhspan(
            -half, half, color=PLAY_COLOUR, alpha=0.35, lw=0, gid="backlash",
            label=f"play ±b/2 = ±{half:.3g} mrad",
        )  # fmt: skip
        ax_t.plot(t, deflection[:, j], color="tab:blue", lw=0.6, label="q_m − q")
        ax_t.set_ylabel(f"{JOINTS[j]}\nq_m − q [mrad]")
        ax_t.grid(alpha=0.3)
        if j:
            ax_t.sharex(axes[0, 0])
        zoom = _zoom(t, deflection[:, j], window)
        q0 = q[zoom, j][len(q[zoom, j]) // 2]
        link = (q[zoom, j] - q0) * MRAD
        lo, hi = float(link.min()), float(link.max())
        ax_z.fill_between([lo, hi], [lo - half, hi - half], [lo + half, hi + half],
                          color=PLAY_COLOUR, alpha=0.35, lw=0)  # fmt: skip
        for sign in (1, -1):
            ax_z.plot(
                [lo, hi], [lo + sign * half, hi + sign * half], gid="backlash",
                label="q_m = q ± b/2" if sign > 0 else None, **PEAK_STYLE,
            )  # fmt: skip
        ax_z.plot(link, (motor[zoom, j] - q0) * MRAD, color="tab:blue", lw=1.0, marker=".", ms=2)
        ax_z.set_title(f"t = {t[zoom][0]:.3f}–{t[zoom][-1]:.3f} s", fontsize=8)
        ax_z.set_ylabel("q_m − q₀ [mrad]")
        ax_z.set_aspect("equal", adjustable="datalim")
        ax_z.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 1].set_xlabel("link angle q − q₀ [mrad]")
    for j in range(2):
        axes[j, 0].tick_params(labelbottom=False)
    axes[0, 0].legend(loc="upper right", fontsize=7, framealpha=0.9)
    axes[0, 1].legend(loc="upper left", fontsize=7, framealpha=0.9)
    fig.suptitle(
        f"Drive {drive.preset}: gear deflection (backlash {drive.backlash * MRAD:.3g} mrad, "
        f"stiffness {drive.stiffness:.3g} N m/rad)"
    )
    fig.tight_layout()
    return fig


def drive_figures(result: SimulationResult, drive: Drive, directory: Path) -> list[Path]:
    """``drive_currents.png`` and ``drive_backlash.png`` in ``directory``; nothing (``[]``)
    for a run in torque mode."""
    if result.current is None or drive.ideal:
        return []
    directory = Path(directory)
    return [
        _save(currents_figure(result, drive), directory / "drive_currents.png"),
        _save(backlash_figure(result, drive), directory / "drive_backlash.png"),
    ]
