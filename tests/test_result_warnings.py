"""Warnings where a result needs a second look: a best point on the edge of its search
box (tune, sweep) and a run at its torque limit after the start."""

from __future__ import annotations

import dataclasses
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.cli import main
from deltarobot.errors import ResultWarning
from deltarobot.metrics import time_at_limit
from deltarobot.studies import run_sweep, run_tune
from deltarobot.studies.box import edge_keys, edge_warning, grid_edges

# --- the search box -----------------------------------------------------------------------


def test_edge_keys_find_a_gain_at_its_bound():
    box = {"k_s": (0.0885, 8.85), "lam": (17.0, 1700.0)}
    assert edge_keys({"k_s": 8.847, "lam": 170.0}, box) == ["k_s = 8.847 at its upper bound 8.85"]
    assert edge_keys({"k_s": 0.089, "lam": 1650.0}, box) == [
        "k_s = 0.089 at its lower bound 0.0885",
        "lam = 1650 at its upper bound 1700",
    ]
    assert edge_keys({"k_s": 1.0, "lam": 170.0}, box) == []


def test_grid_edges_need_three_values():
    axes = [
        SimpleNamespace(key="k_s", values=(0.5, 1.0, 2.0)),
        SimpleNamespace(key="k", values=(1.0, 2.0)),
    ]
    assert grid_edges(axes, {"k_s": 2.0, "k": 1.0}) == ["k_s = 2 at the grid's last value"]
    assert grid_edges(axes, {"k_s": 1.0, "k": 2.0}) == []


def test_edge_warning_says_what_to_widen():
    with pytest.warns(
        ResultWarning,
        match=r"of the sweep lies on the edge of its search box \(k = 1\): .*widen --grid",
    ):
        text = edge_warning("sweep", ["k = 1"], "--grid")
    assert text is not None and text.startswith("the best point of the sweep")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert edge_warning("sweep", [], "--grid") is None


def test_a_sweep_whose_best_point_is_on_the_grid_edge_warns(base, tmp_path):
    with pytest.warns(ResultWarning, match="k_s = 1 at the grid's first value"):
        res = run_sweep(
            base, ["k_s=1,2,4"], controller="csmc", out=tmp_path, progress=False, figures=False
        )
    assert res.points[res.best]["k_s"] == 1.0
    assert (
        "**Warning:** the best point of the sweep lies on the edge"
        in (tmp_path / "report.md").read_text()
    )


def test_a_tune_that_ends_on_its_bound_warns(base, tmp_path):
    start = base.with_controller("csmc", k_s=3.0)  # the cost grows with k_s above 1
    with pytest.warns(ResultWarning, match="k_s = .* at its lower bound 2"):
        res = run_tune(
            start, keys=["k_s"], bounds=["k_s=2:8"], budget=8, n_samples=1, out=tmp_path,
            progress=False, figures=False,
        )  # fmt: skip
    assert res.best_gains["k_s"] == pytest.approx(2.0, rel=0.02)
    assert "**Warning:** the best point of the tune" in (tmp_path / "report.md").read_text()


# --- the torque limit ---------------------------------------------------------------------


def test_time_at_limit_counts_the_steady_window_only():
    t = np.linspace(0.0, 4.0, 401)
    tau = np.zeros((401, 3))
    tau[:50, :] = 10.0  # the start transient: not counted
    tau[300:350, 1] = -10.0  # 50 of the 201 samples at t >= 2 s, joint 2
    assert time_at_limit(t, tau, 10.0) == (pytest.approx(50 / 201), (2,))
    assert time_at_limit(t, tau, np.inf) == (0.0, ())
    assert time_at_limit(t[:100], tau[:100], 10.0) == (0.0, ())  # no steady window


def test_a_run_at_its_torque_limit_after_the_start_warns(base):
    tight = dataclasses.replace(base, torque_limit=1.6)
    with pytest.warns(ResultWarning, match=r"at its ±1.6 N m limit for .* % of t ≥ 2 s \(joint"):
        res = dr.simulate(tight)
    assert res.info["notes"] and "saturated loop" in res.info["notes"][-1]
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResultWarning)
        assert dr.simulate(base).info["notes"] == []  # the thesis run stays below its limit


def test_the_cli_prints_the_note_once(tmp_path, capsys):
    out = tmp_path / "r"
    assert (
        main(
            ["run", "--duration", "2.5", "--set", "simulation.torque_limit=1.6", "--out", str(out)]
        )
        == 0
    )
    captured = capsys.readouterr()
    assert captured.out.count("N m limit for") == 1 and "ResultWarning" not in captured.err
    assert "**Note:** the torque is at its ±1.6 N m limit" in (out / "report.md").read_text()


def test_the_cli_prints_an_edge_warning_as_one_line(tmp_path, capsys):
    argv = ["tune", "--controller", "csmc", "--gains", "k_s", "--bounds", "k_s=0.2:0.885"]
    argv += ["--samples", "1", "--budget", "6", "--duration", "2.5", "--no-progress"]
    assert main([*argv, "--out", str(tmp_path / "t")]) == 0
    err = capsys.readouterr().err
    assert err.count("deltarobot tune: warning: the best point of the tune lies on the edge") == 1
    assert "k_s = 0.885 at its upper bound 0.885" in err and "ResultWarning" not in err
