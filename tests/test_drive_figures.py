"""The figures and the report section of a run with the drive chain (report/drive_figures.py)."""

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pytest

import deltarobot as dr
from deltarobot.metrics import Metrics
from deltarobot.report import drive_figures as F
from deltarobot.report.run_report import save_run
from deltarobot.report.tables import drive_section, thermal_verdict

DRIVE = dataclasses.replace(dr.load_scenario("thesis-circle-drive"), duration=2.5)
TORQUE = dataclasses.replace(dr.load_scenario("thesis-circle-digital"), duration=2.5)
NAMES = ("drive_currents.png", "drive_backlash.png")


@pytest.fixture(scope="module")
def drive_run():
    return dr.simulate(DRIVE)


def _gid(ax, gid):
    return [a for a in (*ax.lines, *ax.patches) if a.get_gid() == gid]


def test_a_drive_run_folder_has_the_drive_figures_and_section(tmp_path, drive_run):
    out = save_run(drive_run, DRIVE, tmp_path / "drive")
    for name in NAMES:
        assert (out / name).stat().st_size > 10_000
    report = (out / "report.md").read_text()
    assert "## The drive" in report and "`maxon-re40-precision`" in report
    assert "![drive_currents](drive_currents.png)" in report
    assert "copper loss" in report and "shaft work" in report


def test_a_torque_mode_run_folder_has_neither(tmp_path):
    res = dr.simulate(TORQUE)
    out = save_run(res, TORQUE, tmp_path / "torque")
    assert (out / "torques.png").is_file()
    assert not any((out / name).exists() for name in NAMES)
    assert "## The drive" not in (out / "report.md").read_text()
    assert F.drive_figures(res, DRIVE.drive, tmp_path) == []
    with pytest.raises(ValueError, match="torque mode"):
        F.currents_figure(res, DRIVE.drive)
    with pytest.raises(ValueError, match="torque mode"):
        F.backlash_figure(res, DRIVE.drive)


def test_the_currents_figure_draws_the_series_against_the_limits(drive_run):
    d = DRIVE.drive
    fig = F.currents_figure(drive_run, d)
    axes = fig.axes
    assert len(axes) == 6  # currents (top row) and voltages (bottom row) per joint
    for j in range(3):
        ax_i, ax_u = axes[j], axes[3 + j]
        np.testing.assert_array_equal(ax_i.lines[0].get_ydata(), drive_run.current[:, j])
        np.testing.assert_array_equal(ax_u.lines[0].get_ydata(), drive_run.voltage[:, j])
        for ax, gid, limit in (
            (ax_i, "peak_current", d.peak_current),
            (ax_i, "continuous_current", d.continuous_current),
            (ax_u, "bus_voltage", d.voltage),
        ):
            levels = sorted(line.get_ydata()[0] for line in _gid(ax, gid))
            assert levels == [-limit, limit], gid
            assert all(line.get_linestyle() != "-" for line in _gid(ax, gid))  # dashed
        (rms,) = _gid(ax_i, "rms_current")
        assert rms.get_ydata()[0] == drive_run.metrics.rms_current_A[j]
        assert ax_i.get_ylim()[1] > d.peak_current and ax_u.get_ylim()[1] > d.voltage
        assert ax_u.get_xlabel() == "time [s]"
    peak_style = _gid(axes[0], "peak_current")[0].get_linestyle()
    assert _gid(axes[0], "continuous_current")[0].get_linestyle() != peak_style
    assert "[A]" in axes[0].get_ylabel() and "[V]" in axes[3].get_ylabel()
    plt.close(fig)


def test_the_backlash_figure_draws_the_deflection_against_the_play(drive_run):
    d = DRIVE.drive
    half = 0.5 * d.backlash * 1e3  # mrad
    fig = F.backlash_figure(drive_run, d)
    axes = fig.axes
    assert len(axes) == 6  # per joint: deflection against time, motor against link angle
    for j in range(3):
        ax_t, ax_z = axes[2 * j], axes[2 * j + 1]
        (band,) = _gid(ax_t, "backlash")
        y = band.get_path().transformed(band.get_patch_transform()).vertices[:, 1]
        assert (y.min(), y.max()) == pytest.approx((-half, half))
        deflection = 1e3 * (drive_run.motor_angle[:, j] - drive_run.q[:, j])
        np.testing.assert_allclose(ax_t.lines[0].get_ydata(), deflection)
        assert "[mrad]" in ax_t.get_ylabel() and "[mrad]" in ax_z.get_ylabel()
        edges = _gid(ax_z, "backlash")  # q_m = q ± b/2
        offsets = sorted(float(np.mean(e.get_ydata() - e.get_xdata())) for e in edges)
        assert offsets == pytest.approx([-half, half])
        (path,) = [line for line in ax_z.lines if line.get_gid() is None]
        # the motor angle against the link angle over a window of consecutive samples:
        # their difference is the deflection of those samples
        x, ym = path.get_xdata(), path.get_ydata()
        k = int(np.argmin(np.abs(deflection - (ym[0] - x[0]))))
        np.testing.assert_allclose(ym - x, deflection[k : k + len(x)], atol=1e-9)
        assert 0.0 in x  # relative to the link angle at the window's middle
    assert axes[-2].get_xlabel() == "time [s]" and "[mrad]" in axes[-1].get_xlabel()
    plt.close(fig)


def _metrics(rms, peak=(3.87, 3.87, 3.87)):
    return Metrics(
        rms_joint_error_rad=[0.0] * 3, rms_xyz_error_m=[0.0] * 3, max_joint_error_rad=[0.0] * 3,
        max_xyz_error_m=[0.0] * 3, convergence_time_s=1.0, peak_torque_Nm=[10.0] * 3,
        peak_steady_torque_Nm=[10.0] * 3, rms_torque_Nm=[1.0] * 3, chattering_Nm_per_s=0.0,
        control_energy_J=1.0, t_steady_s=2.0, convergence_tol_rad=5e-3,
        peak_current_A=list(peak), rms_current_A=list(rms), electrical_energy_J=100.0,
        copper_loss_J=80.0, shaft_work_J=19.5, magnetic_energy_change_J=0.5,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("rms", "sustainable", "worst"),
    [((3.0, 3.6, 2.0), False, 2), ((3.0, 3.3, 3.4), True, 3), ((3.41, 1.0, 1.0), True, 1)],
)
def test_the_report_states_the_thermal_verdict(rms, sustainable, worst):
    d = dr.drive_preset("maxon-re40-precision")  # continuous 3.41 A
    assert d.continuous_current == pytest.approx(3.41, abs=5e-3)
    d = d.replace(continuous_current=3.41)
    v = thermal_verdict(_metrics(rms), d.continuous_current)
    assert (v.sustainable, v.worst_joint, v.rms_A) == (sustainable, worst, max(rms))
    text = "\n".join(drive_section(_metrics(rms), d))
    if sustainable:
        assert "can sustain this cycle continuously" in text and "cannot" not in text
    else:
        assert "cannot sustain this cycle continuously" in text
    assert f"joint {worst}" in v.sentence()
    assert "electrical 100 J = copper loss 80 J + shaft work 19.5 J + magnetic 0.5 J" in text
    assert "26 % of the peak rating" in text  # 3.87 of 15 A
    at_peak = "\n".join(drive_section(_metrics(rms, peak=(15.0, 2.0, 2.0)), d))
    assert "at the amplifier's peak rating" in at_peak


def test_a_torque_mode_run_has_no_drive_section():
    m = dataclasses.replace(_metrics((1.0, 1.0, 1.0)), peak_current_A=None, rms_current_A=None)
    assert drive_section(m, dr.drive_preset("maxon-re40-precision")) == []
    assert drive_section(_metrics((1.0, 1.0, 1.0)), dr.Drive()) == []
    with pytest.raises(ValueError, match="torque mode"):
        thermal_verdict(m, 3.41)
