"""Figure of joint torques from inverse dynamics, one curve per model."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..run_folder import save_figure


def torques_figure(
    t: NDArray[np.float64],
    torques: Mapping[str, NDArray[np.float64]],
    path: str | Path,
    title: str = "Inverse-dynamics joint torques",
) -> Path:
    """Plot joint torques against time, one panel per joint, and save a PNG.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Times [s].
    torques : mapping of str to ndarray, shape (N, 3)
        Torques [N m] per model label; the first is drawn as the reference (solid).
    path : str or Path
        Output PNG file.
    title : str
        Figure title.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        ``torques`` is empty or an array is not of shape (N, 3).
    """
    if not torques:
        raise ValueError("torques must name at least one model")
    for label, tau in torques.items():
        if np.shape(tau) != (len(t), 3):
            raise ValueError(
                f"torques[{label!r}] must have shape ({len(t)}, 3) [N m], got {np.shape(tau)}"
            )
    fig = Figure(figsize=(8, 7))  # no pyplot: a notebook's backend is left alone
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True)
    styles = ("-", "--", ":", "-.")
    for j, ax in enumerate(axes):
        for k, (label, tau) in enumerate(torques.items()):
            ax.plot(t, np.asarray(tau)[:, j], styles[k % len(styles)], lw=1.2, label=label)
        ax.set_ylabel(f"joint {j + 1}\nτ [N m]")
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    out = Path(path)
    save_figure(fig, out, dpi=110)
    return out
