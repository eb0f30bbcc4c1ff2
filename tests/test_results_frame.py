"""Notebook-ready results: DataFrames, figures that return themselves, compare --runs."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

import deltarobot as dr
from deltarobot import run_folder
from deltarobot.cli import main
from deltarobot.report import figures
from deltarobot.report.tables import claims_not_applicable


@pytest.fixture(scope="module")
def csmc_saved(base, tmp_path_factory):
    """A 2.5 s CSMC run of thesis-circle, saved."""
    res = dr.simulate(base.with_controller("csmc"))
    return res, res.save(tmp_path_factory.mktemp("csmc") / "csmc")


# --- DataFrames ---------------------------------------------------------------------------


def test_the_dataframe_holds_the_csv_columns_indexed_by_time(result, saved):
    df = result.to_dataframe()
    csv = run_folder.read_table(saved / run_folder.TIMESERIES_FILE)
    assert df.index.name == "t" and np.array_equal(df.index.to_numpy(), csv["t"])
    assert list(df.columns) == [c for c in csv if c != "t"]
    for col in df.columns:
        assert np.array_equal(df[col].to_numpy(), csv[col]), col
    units = df.attrs["units"]
    assert units["t"] == "s" and units["q1"] == "rad" and units["dq3_ref"] == "rad/s"
    assert units["tau2"] == "N m" and units["x"] == "m" and units["s1"] == "rad"
    assert units["b0_hat_1"] == ""  # ANFTSMC's states: their units depend on the law
    assert set(units) == {"t", *df.columns}
    assert df.attrs["info"]["controller"] == "anftsmc"


def test_a_loaded_run_gives_the_same_dataframe(result, saved):
    pd.testing.assert_frame_equal(dr.load_run(saved).to_dataframe(), result.to_dataframe())
    assert dr.load_run(saved).to_dataframe().attrs["units"] == result.to_dataframe().attrs["units"]


def test_the_sliding_variable_has_its_controllers_unit(csmc_saved):
    res, _ = csmc_saved
    assert res.to_dataframe().attrs["units"]["s1"] == "rad/s"
    assert run_folder.sliding_unit("MyController") == ""


# --- figures ------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", list(figures.PLOTS))
def test_every_plot_returns_a_figure(result, kind):
    fig = result.plot(kind)
    assert isinstance(fig, Figure) and fig.axes


def test_a_plot_draws_into_axes_of_your_own(result):
    fig = Figure()
    ax = fig.subplots()
    assert figures.torques(result, ax=ax) is fig
    assert len(ax.lines) == 3  # the three joints on one Axes
    assert [line.get_label() for line in ax.lines] == [f"anftsmc, joint {j}" for j in (1, 2, 3)]
    axes = Figure().subplots(3, 1)
    assert result.plot("joint_errors", ax=list(axes)) is axes[0].get_figure()
    assert all(len(a.lines) == 1 for a in axes)


def test_the_paths_draw_into_a_3d_or_a_plain_axes(result):
    fig = Figure()
    ax3, axy = fig.add_subplot(1, 2, 1, projection="3d"), fig.add_subplot(1, 2, 2)
    assert result.plot("paths", ax=ax3) is fig and len(ax3.lines) == 2 and not axy.lines
    assert result.plot("paths", ax=axy) is fig and len(axy.lines) == 2
    assert np.allclose(axy.lines[1].get_xdata(), result.p[:, 0] * 1e3)


def test_bad_plot_requests_say_what_is_allowed(result):
    with pytest.raises(ValueError, match="unknown plot 'bode'; choose from joint_tracking"):
        result.plot("bode")
    with pytest.raises(ValueError, match="a sequence of 3, got 2"):
        result.plot("torques", ax=list(Figure().subplots(2, 1)))
    with pytest.raises(ValueError, match="2 labels for 1 runs"):
        figures.torques(result, ["a", "b"])
    no_states = dataclasses.replace(result, z=result.z[:, :0], state_names=())
    with pytest.raises(ValueError, match="has no internal states"):
        no_states.plot("adaptive_estimates")


def test_errors_are_plotted_in_the_tables_units(result):
    fig = result.plot("joint_errors")
    assert np.allclose(fig.axes[0].lines[0].get_ydata(), result.e[:, 0] * 1e3)
    assert "[mrad]" in fig.axes[0].get_ylabel()
    xyz = result.plot("xyz_errors")
    assert np.allclose(xyz.axes[2].lines[0].get_ydata(), (result.p - result.p_ref)[:, 2] * 1e3)
    assert xyz.axes[2].get_ylabel() == "z\nerror [mm]"


def test_the_sliding_axis_names_its_unit(result, csmc_saved):
    assert result.plot("sliding_variables").axes[0].get_ylabel().endswith("σ [rad]")
    csmc = csmc_saved[0].plot("sliding_variables").axes[0].get_ylabel()
    assert csmc.endswith("σ [rad/s]")
    mixed = figures.sliding_variables([result, csmc_saved[0]]).axes[0].get_ylabel()
    assert mixed.endswith("σ")  # two units: none claimed


def test_the_3d_path_has_equal_axes(result):
    ax3 = result.plot("paths").axes[0]
    spans = [np.ptp(getattr(ax3, f"get_{a}lim")()) for a in "xyz"]
    assert np.allclose(spans, spans[0]) and spans[0] >= figures.Z_WINDOW_MM
    assert np.allclose(ax3.get_box_aspect(), ax3.get_box_aspect()[0])


def test_compare_errors_keep_every_run_readable(result, csmc_saved, tmp_path):
    fig = figures.joint_errors([result, csmc_saved[0]], log=True)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    assert np.allclose(ax.lines[1].get_ydata(), np.abs(csmc_saved[0].e[:, 0]) * 1e3)
    assert ax.get_ylim()[0] > 0
    paths = figures.compare_figures([result, csmc_saved[0]], ["a", "c"], tmp_path)
    assert [p.name for p in paths] == [
        "compare_joint_tracking.png",
        "compare_joint_errors.png",
        "compare_torques.png",
        "compare_paths.png",
        "compare_xyz_errors.png",
    ]


# --- compare --runs -------------------------------------------------------------------------


def test_compare_runs_loads_saved_runs_without_simulating(
    saved, csmc_saved, tmp_path, monkeypatch, capsys
):
    from deltarobot.cli import cmd_run

    def no_simulation(*args, **kwargs):
        raise AssertionError("compare --runs simulated")

    monkeypatch.setattr(cmd_run, "simulate", no_simulation)
    out = tmp_path / "cmp"
    assert main(["compare", "--runs", str(saved), str(csmc_saved[1]), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "circle " in text and "csmc " in text and "thesis claims hold" in text
    md = (out / "compare.md").read_text()
    assert md.startswith(f"# Comparison of saved runs `{saved}`, `{csmc_saved[1]}`")
    assert {p.name for p in out.iterdir()} == {
        "compare.md",
        "report.html",  # issue 14, item 2: every compare writes the interactive report
        *(
            f"compare_{k}.png"
            for k in ("joint_tracking", "joint_errors", "torques", "paths", "xyz_errors")
        ),
    }


def test_compare_runs_reads_the_trajectory_of_an_older_folder(saved, tmp_path, capsys):
    import json
    import shutil

    old = shutil.copytree(saved, tmp_path / "old")
    metrics = json.loads((old / "metrics.json").read_text())
    del metrics["info"]["trajectory"]  # as written before runs named their trajectory
    (old / "metrics.json").write_text(json.dumps(metrics))
    assert main(["compare", "--runs", str(old), "--out", str(tmp_path / "a")]) == 0
    assert "not checked (the thesis's claims are about its circle" in capsys.readouterr().out
    (old / "scenario.toml").write_text(dr.load_scenario("thesis-circle").to_toml())
    assert main(["compare", "--runs", str(old), "--out", str(tmp_path / "b")]) == 0
    assert "old: thesis claims hold" in capsys.readouterr().out


def test_compare_runs_refuses_scenario_options_and_missing_folders(saved, tmp_path, capsys):
    o = str(tmp_path / "o")
    cases = [
        (["--controllers", "pd", "--duration", "3"], "it takes no --controllers, --duration"),
        ([str(tmp_path / "nowhere"), "--out", o], "run directory .*nowhere does not exist"),
        ([str(saved), "--out", o], "a run folder is given twice"),
    ]
    for extra, message in cases:
        argv = ["compare", "--runs", str(saved), *extra]
        if extra[0].startswith("--"):
            argv = ["compare", *extra, "--runs", str(saved)]
        assert main(argv) == 2
        assert re.search(message, capsys.readouterr().err), message
    assert not (tmp_path / "o").exists()


# --- thesis verdicts where they apply -------------------------------------------------------


@pytest.mark.parametrize(
    ("trajectory", "controller", "applies"),
    [
        ("circle", "anftsmc", True),
        ("figure8", "csmc-thesis", True),
        ("pick-and-place", "anftsmc", False),
        ("helix", "csmc", False),
        ("circle", "pd", False),
        ("circle", "MyController", False),
        (None, "anftsmc", False),
    ],
)
def test_thesis_verdicts_only_for_its_trajectories_and_controllers(trajectory, controller, applies):
    why = claims_not_applicable({"trajectory": trajectory, "controller": controller})
    assert (why is None) == applies
    if not applies:
        assert "thesis's claims are about its" in why


def test_a_run_report_off_the_thesis_path_gives_no_verdict(result, tmp_path):
    from deltarobot.report.run_report import save_run

    helix = dataclasses.replace(result, info={**result.info, "trajectory": "helix"})
    out = save_run(helix, dr.load_scenario("thesis-circle"), tmp_path / "helix")
    report = (out / "report.md").read_text()
    assert "Not checked: the thesis's claims are about its circle and figure-8" in report
    assert "holds" not in report


def test_controller_states_get_one_panel_per_group_with_its_unit():
    sc = dataclasses.replace(dr.load_scenario("thesis-circle-drive-compensated"), duration=0.05)
    fig = dr.simulate(sc).plot("adaptive_estimates")  # DOB-CSMC: the observer's q̂, q̇̂, f̂
    labels = [a.get_ylabel() for a in fig.axes]
    assert labels == ["observer q̂ [rad]", "observer q̇̂ [rad/s]", "observer f̂ [rad/s²]"]
    assert figures.state_groups(("b0_hat_1", "b0_hat_2", "w_1", "started")) == {
        "b0_hat": [0, 1],
        "w": [2],
        "started": [3],
    }
