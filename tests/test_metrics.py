"""Metrics against hand-computed values and against the saved time series."""

import json

import numpy as np
import pytest

from deltarobot import metrics


def test_rms_convergence_and_chattering_by_hand():
    t = np.linspace(0.0, 4.0, 401)
    e = np.zeros((401, 3))
    e[t < 1.0] = 0.01  # large until t = 1 s, then exact
    e[t >= 2.0, 0] = 0.001 * np.sin(2 * np.pi * t[t >= 2.0])
    tau = np.zeros((401, 3))
    tau[::2, 1] = 1.0  # a square wave on joint 2: variation 1 N m per sample
    q_ref = np.zeros((401, 3))
    m = metrics.compute(t, e, q_ref, np.zeros((401, 3)), tau, np.zeros((401, 3)), q_ref)
    assert m.convergence_time_s == pytest.approx(1.0)
    assert m.rms_joint_error_rad[0] == pytest.approx(0.001 / np.sqrt(2), rel=2e-2)
    steady = t >= 2.0
    expected = np.sum(np.abs(np.diff(tau[steady, 1]))) / 2.0 / 3.0  # mean over 3 joints
    assert m.chattering_Nm_per_s == pytest.approx(expected)


def test_never_converging_run_reports_inf():
    t = np.linspace(0, 3, 31)
    e = np.full((31, 3), 0.1)
    assert metrics.convergence_time(t, e) == np.inf


def test_short_run_is_a_clear_error():
    t = np.linspace(0, 1, 11)
    z = np.zeros((11, 3))
    with pytest.raises(ValueError, match="before the steady-state window"):
        metrics.compute(t, z, z, z, z, z, z)


def test_cli_run_metrics_agree_with_timeseries(tmp_path):
    from deltarobot.cli import main

    out = tmp_path / "run"
    assert main(["run", "--duration", "3", "--out", str(out)]) == 0
    data = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    saved = json.loads((out / "metrics.json").read_text())
    steady = data["t"] >= 2.0
    for j in range(3):
        e = data[f"q{j + 1}"][steady] - data[f"q{j + 1}_ref"][steady]
        assert saved["rms_joint_error_rad"][j] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-6)
    for j, axis in enumerate("xyz"):
        e = data[axis][steady] - data[f"{axis}_ref"][steady]
        assert saved["rms_xyz_error_m"][j] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-5)
    assert max(saved["peak_torque_Nm"]) == pytest.approx(
        max(np.abs(data[f"tau{j + 1}"]).max() for j in range(3)), rel=1e-6
    )
    for name in ("report.md", "scenario.toml", "robot.json", "joint_tracking.png", "paths.png"):
        assert (out / name).stat().st_size > 0
