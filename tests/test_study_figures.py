"""The study figures are Figures a notebook shows; the studies write them with ``save``."""

import os

import numpy as np
from matplotlib.figure import Figure

from deltarobot.report import study_figures as F


def _rows(n=40):
    rng = np.random.default_rng(0)
    return [
        {"status": "ok", "rms_joint_error_rad_1": float(v), "chattering_Nm_per_s": float(c)}
        for v, c in zip(rng.uniform(1e-4, 1e-3, n), rng.uniform(1, 50, n), strict=True)
    ] + [{"status": "diverged", "rms_joint_error_rad_1": "nan"}]


def test_every_study_figure_is_a_figure_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rows = _rows()
    figures = {
        "histograms": F.histograms(rows, ["rms_joint_error_rad_1", "chattering_Nm_per_s"]),
        "boxplots": F.boxplots(rows, {"joint RMS error": ["rms_joint_error_rad_1"]}),
        "heatmap": F.heatmap([1, 2, 3], [10, 20], np.array([[1.0, 2, np.nan], [3, 4, 5]]),
                             xlabel="k", ylabel="lambda", title="cost"),
        "sweep_lines": F.sweep_lines([1, 2, 3], {"cost": [3, 2, 1]}, xlabel="k"),
        "pareto": F.pareto({"csmc": ([1e-3, 2e-3], [10.0, 5.0], [True, True])}),
        "tuning_history": F.tuning_history([5.0, 4.0, 4.5, 3.0], start=6.0),
    }  # fmt: skip
    assert os.listdir(tmp_path) == []
    for name, fig in figures.items():
        assert isinstance(fig, Figure), name
        assert fig.axes, name
    assert len([ax for ax in figures["histograms"].axes if ax.get_visible()]) == 2
    path = F.save(figures["pareto"], tmp_path / "f" / "pareto.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _panels_fit(fig):
    """Whether every visible panel, with its tick and axis labels and title, lies inside
    the figure and clear of the others (pixel boxes after a draw)."""
    renderer = fig.canvas.get_renderer()
    fig.draw(renderer)
    boxes = [ax.get_tightbbox(renderer) for ax in fig.axes if ax.get_visible()]
    page = fig.bbox
    inside = all(
        b.x0 >= page.x0 and b.y0 >= page.y0 and b.x1 <= page.x1 and b.y1 <= page.y1 for b in boxes
    )
    apart = all(not a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1 :])
    return inside and apart


def test_fixed_layout_of_the_monte_carlo_figures_keeps_labels_inside_and_apart():
    """Histograms and box plots are laid out by fixed margins, not tight layout: their
    labels (long tick values included) must still fit, and a squeezed grid must not."""
    rng = np.random.default_rng(1)
    cols = ["rms_xyz_error_m_x", "convergence_time_s", "control_energy_J", "rms_torque_Nm_1"]
    rows = [{"status": "ok", **{c: float(v) for c in cols}} for v in rng.uniform(3e-5, 3.4e-5, 200)]
    hist = F.histograms(rows, cols, title="Monte Carlo, 200 runs")
    box = F.boxplots(rows, {"end-effector RMS error": ["rms_xyz_error_m_x"], "energy": cols[2:3]})
    assert _panels_fit(hist)
    assert _panels_fit(box)
    hist.subplots_adjust(wspace=0.0, left=0.0)  # the check can fail
    assert not _panels_fit(hist)
