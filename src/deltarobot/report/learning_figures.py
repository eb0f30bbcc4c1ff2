"""The figure of a learning run (``deltarobot learn``): errors against the trial.

The input is the per-trial table (``LearningResult.columns()``, the columns of
``learning.csv``), so the figure can be redrawn from the file alone.
:func:`learning_figure` returns the matplotlib :class:`~matplotlib.figure.Figure` (on an
Agg canvas of its own), so that a notebook can restyle it; :func:`save_learning_figure`
writes it as a PNG.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from numpy.typing import ArrayLike

from ..run_folder import save_figure


def learning_figure(columns: Mapping[str, ArrayLike], title: str = "") -> Figure:
    """Left: the worst joint's RMS error of the link (``joint_rms_rad``) and of the
    controller's reading (``measured_rms_rad``) [mrad]; right: the X and Y RMS
    (``x_rms_m``, ``y_rms_m``) [mm]; against the trial (``index``), on log scales."""
    trial = np.asarray(columns["index"], dtype=float)
    fig = Figure(figsize=(10, 4))
    FigureCanvasAgg(fig)
    ax_q, ax_p = fig.subplots(1, 2)
    panels = (
        (ax_q, (("joint_rms_rad", "link"), ("measured_rms_rad", "controller's reading"))),
        (ax_p, (("x_rms_m", "X"), ("y_rms_m", "Y"))),
    )
    for ax, lines in panels:
        for key, label in lines:
            ax.semilogy(trial, 1e3 * np.asarray(columns[key], dtype=float), "o-", label=label)
        ax.set_xlabel("trial")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    ax_q.set_ylabel("joint RMS error, worst joint [mrad]")
    ax_p.set_ylabel("platform RMS error [mm]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def save_learning_figure(
    columns: Mapping[str, ArrayLike], path: str | Path, title: str = ""
) -> Path:
    """:func:`learning_figure` written to ``path`` (PNG)."""
    return save_figure(learning_figure(columns, title), path, dpi=110)
