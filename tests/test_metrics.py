"""Metrics against hand-computed values and against the saved time series."""

import json

import metrics_numpy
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
    z = np.zeros((31, 3))
    assert metrics.compute(t, e, z, z, z, z, z).convergence_time_s == np.inf


@pytest.mark.parametrize("seed", range(6))
def test_compiled_pass_agrees_with_numpy(seed):
    """The one compiled pass against the NumPy definitions, on random series: a noisy
    error that settles at a random time, spikes, a NaN-free torque with jumps."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(300, 3000))
    t = np.sort(rng.uniform(0.0, 6.0, n))
    t[0] = 0.0
    settle = rng.uniform(0.0, 7.0)
    q = rng.normal(0.0, 1e-3, (n, 3)) + np.where(t[:, None] < settle, 0.02, 0.0)
    q_ref, dq, tau, p, p_ref = (rng.normal(0.0, s, (n, 3)) for s in (0.5, 2.0, 3.0, 0.1, 0.1))
    t_steady, tol = rng.uniform(0.5, 4.0), 5e-3
    got = metrics.compute(t, q + q_ref, q_ref, dq, tau, p, p_ref, t_steady, tol).to_dict()
    want = metrics_numpy.compute(t, q + q_ref, q_ref, dq, tau, p, p_ref, t_steady, tol)
    for name, value in want.items():
        assert got[name] == pytest.approx(value, rel=1e-12, abs=0.0), name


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
