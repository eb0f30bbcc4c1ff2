"""The study figures are Figures a notebook shows; the studies write them with ``save``."""

import os

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.text import Text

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
    """Whether every visible panel (with its tick and axis labels and title), the figure's
    title and its legend lie inside the figure and clear of each other (pixel boxes after
    a draw)."""
    renderer = fig.canvas.get_renderer()
    fig.draw(renderer)
    boxes = [ax.get_tightbbox(renderer) for ax in fig.axes if ax.get_visible()]
    texts = [c for c in fig.get_children() if isinstance(c, Text) and c.get_text()]
    boxes += [a.get_window_extent(renderer) for a in [*texts, *fig.legends]]
    page = fig.bbox
    inside = all(
        b.x0 >= page.x0 and b.y0 >= page.y0 and b.x1 <= page.x1 and b.y1 <= page.y1 for b in boxes
    )
    apart = all(not a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1 :])
    return inside and apart


_COLUMNS = [
    "rms_xyz_error_m_x", "convergence_time_s", "control_energy_J", "rms_torque_Nm_1",
    "rms_joint_error_rad_1", "max_joint_error_rad_2", "chattering_Nm_per_s",
    "peak_current_A_3", "copper_loss_J_1",
]  # fmt: skip


@pytest.mark.parametrize("n_columns", [1, 2, 4, 9])
@pytest.mark.parametrize("title", ["", "Monte Carlo of thesis-circle-drive-compensated, 200 runs"])
def test_fixed_layout_of_the_monte_carlo_figures_keeps_labels_inside_and_apart(n_columns, title):
    """Histograms and box plots are laid out by fixed margins, not tight layout: their
    labels (long tick values included), title and legend must still fit."""
    rng = np.random.default_rng(1)
    cols = _COLUMNS[:n_columns]
    values = rng.uniform(3e-5, 3.4e-5, 200)
    rows = [{"status": "ok", **{c: float(v) for c in cols}} for v in values]
    assert _panels_fit(F.histograms(rows, cols, title=title))
    groups = {f"group {c}": [c] for c in cols[: min(n_columns, 5)]}
    assert _panels_fit(F.boxplots(rows, groups))


def test_the_layout_check_fails_for_a_squeezed_grid_and_no_data_has_no_legend():
    rows = [{"status": "ok", **{c: 1e-3 * (1 + i) for c in _COLUMNS}} for i in range(50)]
    hist = F.histograms(rows, _COLUMNS)
    hist.subplots_adjust(wspace=0.0, left=0.0)
    assert not _panels_fit(hist)
    failed = [{"status": "diverged", **dict.fromkeys(_COLUMNS[:2], "nan")}]
    assert not F.histograms(failed, _COLUMNS[:2]).legends
    assert F.histograms(rows, _COLUMNS[:2]).legends
