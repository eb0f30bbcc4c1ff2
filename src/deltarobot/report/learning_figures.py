"""The figure of a learning run (``deltarobot learn``): errors against the trial.

:func:`learning_figure` returns the matplotlib :class:`~matplotlib.figure.Figure` (on an
Agg canvas of its own), so that a notebook can restyle it; :func:`save_learning_figure`
writes it as a PNG.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ..run_folder import save_figure

if TYPE_CHECKING:
    from ..learning import LearningResult


def learning_figure(result: LearningResult) -> Figure:
    """Left: the worst joint's RMS error of the link and of the controller's reading
    [mrad]; right: the X and Y RMS [mm]; both over t ≥ 2 s against the trial (0: no
    correction), on log scales."""
    trials = result.trials
    index = [tr.index for tr in trials]
    fig = Figure(figsize=(10, 4))
    FigureCanvasAgg(fig)
    ax_q, ax_p = fig.subplots(1, 2)
    for key, label in (("joint_rms_rad", "link"), ("measured_rms_rad", "controller's reading")):
        ax_q.semilogy(index, [1e3 * getattr(tr, key) for tr in trials], "o-", label=label)
    for key, label in (("x_rms_m", "X"), ("y_rms_m", "Y")):
        ax_p.semilogy(index, [1e3 * getattr(tr, key) for tr in trials], "o-", label=label)
    ax_q.set_ylabel("joint RMS error, worst joint [mrad]")
    ax_p.set_ylabel("platform RMS error [mm]")
    settings = result.settings
    for ax in (ax_q, ax_p):
        ax.set_xlabel("trial")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle(
        f"{result.scenario.name}, {result.scenario.controller_name}: learning on the "
        f"{settings.signal} signal, L = {settings.gain:g}, Q at {settings.cutoff_hz:g} Hz, "
        f"lead {settings.lead}"
    )
    fig.tight_layout()
    return fig


def save_learning_figure(result: LearningResult, path: str | Path) -> Path:
    """:func:`learning_figure` written to ``path`` (PNG)."""
    return save_figure(learning_figure(result), path, dpi=110)
